#!/usr/bin/env bash
# The hybrid controller for the Prandtl-Ishlinskii family (docs/tune.md, "A Prandtl-Ishlinskii
# plant"): on the PI P-885.91 log, the PI fit (`pzt identify --model pi`) is the plant; three
# controllers are tuned on it by the same PSO run (seed, budget, index ITSE+AE in um) for a
# 30 um step and simulated on it for that step and for a tracking sine (15 +- 12 um, 5 Hz),
# with the amplifier's input limited to 0..10 V (as scripts/pipeline_cpu.sh runs this log):
#   hybrid, PI inverse    --plant pi-fit --mode hybrid (feedforward u = P^-1[d u_ref])
#   PID alone             --plant pi-fit --mode pid
#   hybrid, BW observer   --plant pi-fit --model bw-fit --mode hybrid (the Bouc-Wen observer of
#                         the Bouc-Wen fit of the same log, datasets/piezo-pi-p885/fit.json)
# References are given in displacement (x_ref = d u_ref, each model's d) so that all three
# track the same target; the indices are in um. Prints a markdown table.
# Usage: bash scripts/pi_hybrid.sh [--budget N]     Env: PZT (default build/pzt).
set -euo pipefail
cd "$(dirname "$0")/.."
pzt=${PZT:-build/pzt}
[[ -x "$pzt" ]] || { echo "pi_hybrid.sh: build first: bash scripts/quickstart.sh build" >&2; exit 2; }
budget=300
[[ "${1:-}" == "--budget" ]] && budget=$2
pi=datasets/piezo-pi-p885
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$pzt" identify "$pi/Model_Vi_Do.dat" --input-col 1 --output-col 5 --output-unit um --rate 200 \
  --model pi --out "$out/pi-fit.json" >/dev/null 2>"$out/identify.log" ||
  { cat "$out/identify.log" >&2; exit 1; }
bw="$pi/fit.json"
# d of each model: the PI fit's nominal gain (docs/model.md) and the Bouc-Wen fit's d.
read -r d_pi d_bw < <(python3 - "$out/pi-fit.json" "$bw" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))["parameters"]
w = [p[f"w{j}"] for j in range(15)]
print(sum(wj * max(0.0, 1 - j / 15) for j, wj in enumerate(w)),
      json.load(open(sys.argv[2]))["parameters"]["d"])
PY
)
volts() { python3 -c "print(repr($1 / $2))"; }
run() {  # label, d, extra options...
  local label=$1 d=$2
  shift 2
  local step sine_a sine_o
  step=$(volts 30e-6 "$d")
  sine_a=$(volts 12e-6 "$d")
  sine_o=$(volts 15e-6 "$d")
  /usr/bin/time -f "%U %S" -o "$out/time" "$pzt" tune --tuner pso --budget "$budget" --seed 1 \
    --quiet --index ITSE+AE --index-unit um --scenario "step:amplitude=$step" "$@" \
    --u-limit 0:10 \
    --out "$out/gains.json" --force >/dev/null 2>"$out/tune.log" ||
    { cat "$out/tune.log" >&2; exit 1; }
  "$pzt" simulate --gains "$out/gains.json" "$@" --signal "step:amplitude=$step" \
    --index-unit um --json "$out/step.json" --force >/dev/null
  "$pzt" simulate --gains "$out/gains.json" "$@" \
    --signal "sine:amplitude=$sine_a,offset=$sine_o,frequency=5" --index-unit um \
    --json "$out/sine.json" --force >/dev/null
  python3 - "$label" "$out/gains.json" "$out/step.json" "$out/sine.json" "$out/time" <<'PY'
import json, sys
label, gains, step, sine, cpu = sys.argv[1:]
g = json.load(open(gains))
s, t = json.load(open(step))["indices"], json.load(open(sine))["indices"]
user, system = map(float, open(cpu).read().split()[-2:])
print(f"| {label} | {g['Kp']:.4g}, {g['Ki']:.4g}, {g['Kd']:.3g} | {s['IAE']:.4g} | "
      f"{s['ITSE+AE']:.4g} | {t['IAE']:.4g} | {t['ITSE+AE']:.4g} | {user + system:.1f} s |")
PY
}
echo "| controller (plant: PI fit) | Kp, Ki, Kd | step IAE [um s] | step ITSE+AE | sine IAE [um s] | sine ITSE+AE | tune CPU |"
echo "|---|---|---|---|---|---|---|"
run "hybrid, PI inverse feedforward" "$d_pi" --plant "$out/pi-fit.json" --mode hybrid
run "PID alone" "$d_pi" --plant "$out/pi-fit.json" --mode pid
run "hybrid, Bouc-Wen observer (BW fit)" "$d_bw" --plant "$out/pi-fit.json" --model "$bw" \
  --mode hybrid
printf '\nd: PI fit %.4g m/V, Bouc-Wen fit %.4g m/V; PSO budget %s, seed 1\n' "$d_pi" "$d_bw" "$budget"
printf 'machine: %s cores, %s; load average %s; %s\n' "$(nproc)" \
  "$(lscpu | sed -n 's/^Model name: *//p' | head -1)" "$(cut -d' ' -f1-3 /proc/loadavg)" \
  "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
