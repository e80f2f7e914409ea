#!/usr/bin/env bash
# Robust tuning on the PI P-885.91 stage as fitted (datasets/piezo-pi-p885/fit.json, with its
# standard errors and correlation): the same tuner and budget minimising the nominal cost and the
# mean, worst and CVaR over N plants drawn from the fit, each result checked on a fresh draw of M
# plants (another seed). Prints the markdown table of docs/tune.md#robust-tuning---robust-n.
# Usage: bash scripts/robust_pi.sh [N=16] [M=40]
# Env: PZT (default build/pzt), TUNER (default nlopt:LN_BOBYQA), BUDGET (default 300).
set -euo pipefail
n=${1:-16}
m=${2:-40}
pzt=${PZT:-build/pzt}
tuner=${TUNER:-nlopt:LN_BOBYQA}
budget=${BUDGET:-300}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
problem=(--plant datasets/piezo-pi-p885/fit.json --u-limit 0:10 --scenario step:amplitude=5
         --t-end 0.1 --index ITAE --quiet --budget "$budget" --tuner "$tuner"
         --robust "$n" --robust-check "$m")
echo "| minimised | Kp | Ki | Kd | nominal ITAE | fresh median | fresh q90 | fresh max | PM [deg] | Ms |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for stat in nominal mean cvar:0.25 worst; do
  "$pzt" tune "${problem[@]}" --robust-stat "$stat" --out "$out/gains.json" >/dev/null
  python3 - "$out/gains.json" "$stat" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
c = j["robust"]["check"]
m = j["margins"]
print(f"| {sys.argv[2]} | {j['Kp']:.4g} | {j['Ki']:.4g} | {j['Kd']:.4g} | {c['nominal_cost']:.5g} "
      f"| {c['cost']['median']:.5g} | {c['cost']['q90']:.5g} | {c['cost']['max']:.5g} "
      f"| {m['phase_margin_deg']:.3g} | {m['sensitivity_peak_Ms']:.3g} |")
PY
done
printf '\nmachine: %s cores, %s; N = %s plants, fresh draw M = %s, tuner %s, budget %s\n' \
  "$(nproc)" "$(lscpu | sed -n 's/^Model name: *//p' | head -1)" "$n" "$m" "$tuner" "$budget"
