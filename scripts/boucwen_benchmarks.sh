#!/usr/bin/env bash
# Reruns the fit-time figures of docs/boucwen.md and notes/boucwen.md: the Bouc-Wen oscillator's
# whole fit of the dynoNet training realisation (BM_OscillatorFit), one cost evaluation (residuals,
# Jacobian) and the Jet simulation inside it, now (fixed-step RK4, Jets of the 6 parameters)
# against what the fit used before (adaptive Dormand-Prince at 1e-8, Jets of 12 slots), in the same
# run.
# 3 repetitions, medians of CPU time, with the machine.
# Usage: bash scripts/boucwen_benchmarks.sh [BUILD_DIR]   (default build; needs its
# pzt_benchmarks: cmake --build build --target pzt_benchmarks)
set -euo pipefail
bench="${1:-$(dirname "$0")/../build}/pzt_benchmarks"
[ -x "$bench" ] || { echo "boucwen_benchmarks.sh: no $bench; build the pzt_benchmarks target" >&2; exit 2; }
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%F)"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
"$bench" --benchmark_filter='BM_Oscillator' --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true --benchmark_out="$out" --benchmark_out_format=json \
  >/dev/null
python3 - "$out" <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))["benchmarks"]
med = {r["run_name"]: r for r in runs if r.get("aggregate_name") == "median"}
unit = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
def ms(name): return med[name]["cpu_time"] * unit[med[name]["time_unit"]]
print("| benchmark | CPU time [ms] | counters |")
print("|---|---|---|")
for name, r in med.items():
    counters = ", ".join(f"{k} {r[k]:.4g}" for k in ("lm_iterations", "train_rmse_nm", "steps_per_sample") if k in r)
    print(f"| {name} | {ms(name):.4g} | {counters or '-'} |")
old, new = "BM_OscillatorSimulateJet<12>/0/8", "BM_OscillatorSimulateJet<6>/4/0"
if old in med and new in med:
    print(f"Jet simulation, before / now: {ms(old) / ms(new):.2f}")
PY
