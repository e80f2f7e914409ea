#!/usr/bin/env bash
# Reruns every number and figure of docs/boucwen.md: fits the Bouc-Wen oscillator to the
# benchmark's training realisations, predicts the two official test sets, times the fits,
# checks the benchmark's true parameters, and plots the test predictions and their errors.
#
#   scripts/boucwen.sh [OUT_DIR] [EHH_CSV]
#
# OUT_DIR defaults to results/boucwen. EHH_CSV: a CSV copy (t_s, u_N, y_m) of the EHH authors'
# realisation, which pzt does not ship (its repository states no licence); skipped when absent.
# Needs build/pzt (bash scripts/quickstart.sh build; PZT=path for another binary), jq, gnuplot.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-results/boucwen}"
ehh="${2:-}"
pzt="${PZT:-./build/pzt}"  # PZT=path overrides
data=datasets/boucwen
mkdir -p "$out"
columns=(--time-col t_s --input-col u_N --output-col y_m)

fit() {  # fit NAME TRAIN_CSV
  local name=$1 log=$2
  /usr/bin/time -f "%U" -o "$out/$name.cpu_s" \
    "$pzt" identify "$log" --model bouc-wen-oscillator "${columns[@]}" --skip-samples 8192 \
    --threads 1 --validate-periodic "$data/test_multisine.csv" \
    --validate "$data/test_sinesweep.csv" --force --out "$out/$name.json" > "$out/$name.txt"
  jq -r --arg name "$name" --arg cpu "$(cat "$out/$name.cpu_s")" '
    "\($name): CPU \($cpu) s, train RMSE \(.logs[0].rmse_m) m, multisine test RMSE " +
    "\(.validation_periodic[0].rmse_m) m, sine-sweep test RMSE \(.validation[0].rmse_m) m"' \
    "$out/$name.json"
  jq -r '.parameters | to_entries | map("  \(.key) = \(.value)") | .[]' "$out/$name.json"
}

fit dynonet "$data/train_dynonet.csv"
fit hoekstra "$data/train_hoekstra.csv"
if [ -n "$ehh" ]; then fit ehh "$ehh"; fi

# The benchmark's true parameters (the defaults of --model bouc-wen-oscillator), with and
# without the simulator's decimation filter; and the dynonet fit's predictions for the plots.
simulate() {  # simulate PLANT_ARGS... -- LOG PERIODIC FILTER OUT
  "$pzt" simulate --model bouc-wen-oscillator "$@" > /dev/null
}
rmse() {  # rmse TEST_CSV PREDICTION_CSV: RMSE of y_m over all samples
  paste -d, <(grep -v '^#' "$1") <(grep -v '^#' "$2") |
    awk -F, 'NR > 1 { e = $3 - $6; s += e * e; n++ } END { printf "%.4g", sqrt(s / n) }'
}
for filter in none benchmark-decimation; do
  simulate --input-log "$data/test_multisine.csv" --periodic --output-filter "$filter" \
    --force --out "$out/truth_multisine_$filter.csv"
  simulate --input-log "$data/test_sinesweep.csv" --output-filter "$filter" \
    --force --out "$out/truth_sinesweep_$filter.csv"
  echo "true parameters, output filter $filter: multisine RMSE" \
    "$(rmse "$data/test_multisine.csv" "$out/truth_multisine_$filter.csv") m, sine sweep" \
    "$(rmse "$data/test_sinesweep.csv" "$out/truth_sinesweep_$filter.csv") m"
done
simulate --plant "$out/dynonet.json" --input-log "$data/test_multisine.csv" --periodic \
  --force --out "$out/fit_multisine.csv"
simulate --plant "$out/dynonet.json" --input-log "$data/test_sinesweep.csv" \
  --force --out "$out/fit_sinesweep.csv"

plot() {  # plot TEST_CSV PREDICTION_CSV PNG TITLE
  paste -d, <(grep -v '^#' "$1" | tail -n +2) <(grep -v '^#' "$2" | tail -n +2) > "$out/joined.csv"
  gnuplot <<GNUPLOT
set terminal pngcairo size 1000,640
set output "$3.tmp"
set datafile separator ","
set multiplot layout 2,1 title "$4"
set ylabel "y [mm]"
plot "$out/joined.csv" using 1:(\$3*1e3) with lines title "test set", \
     "" using 1:(\$6*1e3) with lines title "pzt prediction"
set xlabel "t [s]"
set ylabel "error [um]"
plot "$out/joined.csv" using 1:((\$3-\$6)*1e6) with lines title "test - prediction"
unset multiplot
GNUPLOT
  mv "$3.tmp" "$3"
  rm -f "$out/joined.csv"
}
plot "$data/test_multisine.csv" "$out/fit_multisine.csv" "$out/multisine.png" \
  "Multisine test set (one steady-state period) and the prediction of the dynoNet-realisation fit"
plot "$data/test_sinesweep.csv" "$out/fit_sinesweep.csv" "$out/sinesweep.png" \
  "Sine-sweep test set (from rest) and the prediction of the dynoNet-realisation fit"
echo "boucwen.sh: results in $out (fits *.json, predictions *.csv, plots *.png)"
