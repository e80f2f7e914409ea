#!/usr/bin/env bash
# The pipeline's gates on impaired logs (docs/export.md#pzt-pipeline): every log of the identify
# impairment suite (filtered and 1/f noise, quantisation, hum, spikes, drift, delay, creep,
# clipping, jitter, drops, a gap; a random stage per draw, known truth) through `pzt pipeline`
# with its defaults, and the exported controller judged on the TRUE stage: the pipeline's own
# json export command rerun with `--plant truth.json --max-degradation 25` (the pzt law at Ts,
# zero-order hold, from rest; 25 % is the pipeline's own verification limit). Verdicts:
#   deployed-ok: exit 0, and on the true stage the loop is stable and within 25 % of the design;
#   UNSAFE: exit 0, but on the true stage unstable or degraded beyond 25 % (the pipeline's
#     confidently wrong answer);
#   refused: exit 3, no controller file; the table says which gates refused and how far the fit's
#     m/k, b/k and d are from the truth (a refusal of a fit that is right is a false alarm unless
#     a gate on the loop itself refused).
# Prints one row per log and a count; exits 1 when any row is UNSAFE.
#
#   scripts/pipeline_impairments.sh [DRAWS] [SEED] [IMPAIRMENT,...] [-- PIPELINE OPTIONS]
#
# DRAWS defaults to 2, SEED to 1, the impairments to all of them (or "all"); options after --
# go to every pipeline run (e.g. -- --u-limit -30:150, an amplifier wider than the logs' drive).
# Needs build/pzt and build/pzt_make_identify_logs (cmake --build build --target pzt pzt_make_identify_logs).
set -euo pipefail
cd "$(dirname "$0")/.."
positional=()
while (($#)) && [[ $1 != -- ]]; do positional+=("$1"); shift; done
(($#)) && shift
pipeline_options=("$@")
draws="${positional[0]:-2}"
seed="${positional[1]:-1}"
only="${positional[2]:-all}"
pzt="${PZT:-./build/pzt}"
make_logs=./build/pzt_make_identify_logs
for tool in "$pzt" "$make_logs"; do
  [[ -x $tool ]] || { echo "pipeline_impairments.sh: $tool is missing (build it first)" >&2; exit 2; }
done
if [[ $only != all ]]; then
  IFS=, read -ra names <<<"$only"
else
  mapfile -t names < <(./build/pzt_identify_impairments --list | cut -d: -f1)
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

printf '| log | exit | gates refusing | warnings | fit vs truth (worst of m/k, b/k, d) | on the true stage | verdict |\n'
printf '|---|---|---|---|---|---|---|\n'
declare -A count=()
unsafe=0
for name in "${names[@]}"; do
  for ((draw = 0; draw < draws; ++draw)); do
    dir="$work/${name//[^A-Za-z0-9]/_}-$draw"
    label="$("$make_logs" --impaired "$name" "$draw" "$seed" "$dir")"
    rc=0
    "$pzt" pipeline "$dir/log.csv" --out "$dir/run" "${pipeline_options[@]}" >"$dir/out.txt" 2>"$dir/err.txt" || rc=$?
    report="$dir/run/report.md"
    refusing="-"
    warnings=0
    if [[ -f $report ]]; then
      refusing="$(grep -iE '^\|.*\| \*\*refuse' "$report" | cut -d'|' -f2 | sed 's/^ *//;s/ *$//' |
        paste -sd, - || true)"
      [[ -n $refusing ]] || refusing="-"
      warnings="$(grep -cE '^\|.*\| \*\*warn' "$report" || true)"
    fi
    fit_error="-"
    [[ -f $dir/run/fit.json ]] && fit_error="$(python3 - "$dir/run/fit.json" "$dir/truth.json" <<'PY'
import json, sys
fit = json.load(open(sys.argv[1]))["parameters"]
truth = json.load(open(sys.argv[2]))
pairs = {"m/k": (fit["m"] / fit["k"], truth["m"] / truth["k"]),
         "b/k": (fit["b"] / fit["k"], truth["b"] / truth["k"]), "d": (fit["d"], truth["d"])}
name, (f, t) = max(pairs.items(), key=lambda kv: abs(kv[1][0] / kv[1][1] - 1))
print("%s %+.2f %%" % (name, 100 * (f / t - 1)))
PY
)"
    truth="-"
    verdict=""
    if [[ $rc == 0 ]]; then
      # The pipeline's own json export command, on the true stage instead of the fit.
      cmd="$(grep -E '^ +pzt export .*--format json .*--verify' "$report" | head -1 |
        sed -E 's/^ +pzt //; s/--plant [^ ]+/--plant '"${dir//\//\\/}"'\/truth.json/;
                s/--verification [^ ]+//; s/--out [^ ]+/--out '"${dir//\//\\/}"'\/truth_check.json/')"
      vrc=0
      # shellcheck disable=SC2086
      "$pzt" $cmd --max-degradation 25 >"$dir/truth.txt" 2>&1 || vrc=$?
      truth="$(sed -n '/^{/,/^}/p' "$dir/truth.txt" | python3 -c '
import json, sys
try:
    v = json.load(sys.stdin)
    print(("stable" if v["stable"] else "UNSTABLE") + ", %s %+.1f %% vs design, %.0f..%.0f V"
          % (v["index"], v["degradation_pct"], *v["applied_voltage_V"]))
except Exception:
    print("")' || true)"
      [[ -n $truth ]] || truth="exit $vrc"
      if [[ $vrc == 0 ]]; then verdict="deployed-ok"; else verdict="UNSAFE"; unsafe=$((unsafe + 1)); fi
    elif [[ $rc == 3 ]]; then
      verdict="refused"
    else
      verdict="error (exit $rc)"
    fi
    count[$verdict]=$((${count[$verdict]:-0} + 1))
    printf '| %s | %s | %s | %s | %s | %s | %s |\n' "$label" "$rc" "$refusing" "$warnings" "$fit_error" \
      "$truth" "$verdict"
  done
done
printf '\n'
for v in "${!count[@]}"; do printf '%s: %s\n' "$v" "${count[$v]}"; done
((unsafe == 0))
