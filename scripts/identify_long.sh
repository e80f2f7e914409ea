#!/usr/bin/env bash
# Long logs (docs/identify.md "Long logs", notes/identify-measurements.md): the default `pzt
# identify` on the thesis triangle at 10 kHz with 10 nm noise for each SAMPLES given (default
# 1000001), printed as markdown rows: CPU seconds (user + system) and peak RSS (/usr/bin/time),
# bytes per sample, the fit's RMSE and d. With PZT_BASE set, the same for that binary in the same
# session (the two alternated), for a before/after table.
# Usage: bash scripts/identify_long.sh [SAMPLES...] [-- extra pzt identify options...]
# Env: PZT (default build/pzt), PZT_BASE (optional), MAKE_LOGS (default
#      build/pzt_make_identify_logs), LONG_LOG_DIR (default a temporary directory).
set -euo pipefail
cd "$(dirname "$0")/.."
pzt=${PZT:-build/pzt}
make_logs=${MAKE_LOGS:-build/pzt_make_identify_logs}
for tool in "$pzt" "$make_logs"; do
  [[ -x "$tool" ]] || { echo "identify_long.sh: build first ($tool)" >&2; exit 2; }
done
sizes=()
while [[ $# -gt 0 && "$1" != "--" ]]; do sizes+=("$1"); shift; done
[[ "${1:-}" == "--" ]] && shift
[[ ${#sizes[@]} -gt 0 ]] || sizes=(1000001)
dir=${LONG_LOG_DIR:-$(mktemp -d)}
[[ -n "${LONG_LOG_DIR:-}" ]] || trap 'rm -rf "$dir"' EXIT
mkdir -p "$dir"
binaries=("$pzt")
[[ -n "${PZT_BASE:-}" ]] && binaries=("$PZT_BASE" "$pzt")

echo "| build | samples | CPU | peak RSS | bytes/sample | RMSE | d |"
echo "|---|---|---|---|---|---|---|"
for n in "${sizes[@]}"; do
  log="$dir/triangle_$n.csv"
  if [[ ! -s "$log" ]]; then
    duration=$(python3 -c "print(($n - 1) / 1e4)")
    "$make_logs" --long "$log" "$duration"
  fi
  for bin in "${binaries[@]}"; do
    # An existing --out is replaced only with --force, which the options may not hold.
    rm -f "$dir/fit.json"
    /usr/bin/time -f "%U %S %M" -o "$dir/time" "$bin" identify "$log" "$@" --out "$dir/fit.json" \
      >/dev/null 2>"$dir/stderr" || { tail -5 "$dir/stderr" >&2; echo "| $bin | $n | failed |"; continue; }
    python3 - "$dir/fit.json" "$dir/time" "$bin" "$n" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
user, system, kib = map(float, open(sys.argv[2]).read().split()[-3:])
n = int(sys.argv[4])
rss = kib * 1024
print(f"| {sys.argv[3]} | {n:,} | {user + system:.1f} s | {rss / 2**20:.0f} MB "
      f"| {rss / n:.0f} | {1e9 * j['logs'][0]['rmse_m']:.3f} nm | {j['parameters']['d']:.6e} |")
PY
  done
done
printf '\nmachine: %s cores, %s; load average %s; %s\n' "$(nproc)" \
  "$(lscpu | sed -n 's/^Model name: *//p' | head -1)" "$(cut -d' ' -f1-3 /proc/loadavg)" \
  "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
