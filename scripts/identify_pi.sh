#!/usr/bin/env bash
# The PI P-885.91 table of notes/identify-measurements.md ("PI P-885.91"): the documented command
# (no --multistart) with the exponent n fixed at 1 (the default) and with `--free n`, each printed
# as a markdown row with its fit-log and validation RMSE, n, the linear model's figures from the
# same fit.json, and the CPU time of the run (user + system, /usr/bin/time).
# Usage: bash scripts/identify_pi.sh [extra pzt identify options...]
# Env: PZT (default build/pzt).
set -euo pipefail
cd "$(dirname "$0")/.."
pzt=${PZT:-build/pzt}
[[ -x "$pzt" ]] || { echo "identify_pi.sh: build first: bash scripts/quickstart.sh build" >&2; exit 2; }
pi=datasets/piezo-pi-p885
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
command=("$pzt" identify "$pi/Model_Vi_Do.dat" --input-col 1 --output-col 5 --output-unit um
         --rate 200 --validate "$pi/Test_Vi_Do_Di.cols1-5.dat" "$@")
echo "| model | fit log RMSE | validation RMSE | n | CPU time |"
echo "|---|---|---|---|---|"
for variant in "n = 1 (default)|" "--free n|--free n"; do
  label=${variant%%|*}
  extra=${variant#*|}
  # shellcheck disable=SC2086  # extra is one option and its value, or nothing
  /usr/bin/time -f "%U %S" -o "$out/time" "${command[@]}" $extra --out "$out/fit.json" \
    --force >/dev/null 2>"$out/stderr" || { cat "$out/stderr" >&2; exit 1; }
  python3 - "$out/fit.json" "$out/time" "$label" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
user, system = map(float, open(sys.argv[2]).read().split()[-2:])
um = lambda m: f"{1e6 * m:.3f} um"
print(f"| Bouc-Wen stage, {sys.argv[3]} | {um(j['logs'][0]['rmse_m'])} "
      f"| {um(j['validation'][0]['rmse_m'])} | {j['parameters']['n']:.3f} | {user + system:.1f} s |")
if sys.argv[3].startswith("n = 1"):
    lin = j["linear_baseline"]
    print(f"| linear static, x = g u + offset | {um(lin['logs'][0]['rmse_m'])} "
          f"| {um(lin['validation'][0]['rmse_m'])} | | |")
PY
done
printf '\nmachine: %s cores, %s; load average %s; %s\n' "$(nproc)" \
  "$(lscpu | sed -n 's/^Model name: *//p' | head -1)" "$(cut -d' ' -f1-3 /proc/loadavg)" \
  "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
