#!/usr/bin/env bash
# The model families on the PI P-885.91 log (docs/identify.md, "Model families"): each fitted on
# Model_Vi_Do with the documented command and validated on Test_Vi_Do_Di (columns 1-5), printed
# as a markdown row: model, options, parameters estimated, fit-log and validation RMSE, CPU time
# (user + system, /usr/bin/time) and whether the fit converged; then `--model auto` (the family
# chosen by block cross-validation on the training log) and its comparison table.
# Usage: bash scripts/identify_pi_families.sh [extra pzt identify options...]
# Env: PZT (default build/pzt).
set -euo pipefail
cd "$(dirname "$0")/.."
pzt=${PZT:-build/pzt}
[[ -x "$pzt" ]] || { echo "identify_pi_families.sh: build first: bash scripts/quickstart.sh build" >&2; exit 2; }
pi=datasets/piezo-pi-p885
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
command=("$pzt" identify "$pi/Model_Vi_Do.dat" --input-col 1 --output-col 5 --output-unit um
         --rate 200 --validate "$pi/Test_Vi_Do_Di.cols1-5.dat" "$@")
creep="--free creep_0.1s --free creep_1s --free creep_10s --free creep_100s"
echo "| model | options | estimated | fit log RMSE | validation RMSE | CPU time | converged |"
echo "|---|---|---|---|---|---|---|"
for variant in "piezo-stage|" "piezo-stage|--free n" "pi|" "pi|--free g2" "pi|$creep" \
               "pi|--free g2 $creep" "auto|"; do
  model=${variant%%|*}
  extra=${variant#*|}
  # shellcheck disable=SC2086  # extra is a list of options, or nothing
  /usr/bin/time -f "%U %S" -o "$out/time" "${command[@]}" --model "$model" $extra \
    --out "$out/fit.json" --force >/dev/null 2>"$out/stderr" || { cat "$out/stderr" >&2; exit 1; }
  python3 - "$out/fit.json" "$out/time" "$model" "${extra:-(defaults)}" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
user, system = map(float, open(sys.argv[2]).read().split()[-2:])
um = lambda m: f"{1e6 * m:.3f} um"
options = sys.argv[4].replace("--free creep_0.1s --free creep_1s --free creep_10s --free creep_100s",
                              "creep (4 gains)")
model = sys.argv[3]
if "model_selection" in j:
    model = f"auto -> {j['model_selection']['chosen']}"
    table = "\n".join(f"| {c['name']} | {c['parameters']} | {um(c['train_rmse_m'])} | {um(c['cv_rmse_m'])} "
                      f"| {c['cpu_s']:.1f} s |" for c in j["model_selection"]["candidates"])
    open(sys.argv[1] + ".table", "w").write(table + "\n")
print(f"| {model} | {options} | {len(j['free'])} | {um(j['logs'][0]['rmse_m'])} "
      f"| {um(j['validation'][0]['rmse_m'])} | {user + system:.1f} s | {j['converged']} |")
PY
done
if [[ -f "$out/fit.json.table" ]]; then
  printf '\n--model auto, the families compared on the training log:\n\n'
  echo "| family | estimated | train RMSE | CV RMSE | CPU (fits and CV) |"
  echo "|---|---|---|---|---|"
  cat "$out/fit.json.table"
fi
printf '\n(estimated: the free model parameters and the offset, fit.json "free".) machine: %s cores, %s; load average %s; %s\n' \
  "$(nproc)" "$(lscpu | sed -n 's/^Model name: *//p' | head -1)" "$(cut -d' ' -f1-3 /proc/loadavg)" \
  "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
