#!/usr/bin/env bash
# Speed-up of `pzt bench --jobs` on one machine: the same sweep with --jobs 1 and --jobs N,
# wall times, their ratio, and whether the results are identical (runs.csv without the
# wall-time column, summary.csv without the median wall time).
# Usage: bash scripts/bench_jobs.sh [N=2] [extra pzt bench options...]
# Env: PZT (default build/pzt), OUT (default a temporary directory, removed at the end).
set -euo pipefail
jobs=${1:-2}; shift || true
pzt=${PZT:-build/pzt}
out=${OUT:-$(mktemp -d)}
[ -n "${OUT:-}" ] || trap 'rm -rf "$out"' EXIT
sweep=(--tuners pso,ga,nlopt:GN_DIRECT_L,nlopt:LN_BOBYQA,pagmo:cmaes,pagmo:xnes
       --indices iae,itae --seeds 4 --budget 300 --t-end 0.2 --threads 1 --no-plots --quiet "$@")
wall() {  # wall seconds of one sweep into $1 with --jobs $2
  local start end
  start=$(date +%s.%N)
  "$pzt" bench "${sweep[@]}" --jobs "$2" --out "$1" >/dev/null
  end=$(date +%s.%N)
  echo "$end - $start" | bc -l
}
strip() {  # CSV $1 without column named $2
  awk -F, -v name="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == name) c = i }
                         { $c = ""; print }' OFS=, "$1"
}
load0=$(cut -d' ' -f1-3 /proc/loadavg)
t1=$(wall "$out/jobs1" 1)
tn=$(wall "$out/jobs$jobs" "$jobs")
same=yes
cmp -s <(strip "$out/jobs1/runs.csv" wall_time_s) <(strip "$out/jobs$jobs/runs.csv" wall_time_s) || same=no
cmp -s <(strip "$out/jobs1/summary.csv" median_wall_time_s) \
       <(strip "$out/jobs$jobs/summary.csv" median_wall_time_s) || same=no
printf 'machine: %s cores, %s\n' "$(nproc)" "$(lscpu | sed -n 's/^Model name: *//p' | head -1)"
printf 'runs: %s\n' "$(($(wc -l < "$out/jobs1/runs.csv") - 1))"
printf 'load average before / after: %s / %s (a speed-up needs idle cores)\n' "$load0" \
  "$(cut -d' ' -f1-3 /proc/loadavg)"
printf -- '--jobs 1: %.2f s, --jobs %s: %.2f s, speed-up %.2fx, identical results: %s\n' \
  "$t1" "$jobs" "$tn" "$(echo "$t1 / $tn" | bc -l)" "$same"
[ "$same" = yes ]
