#!/usr/bin/env bash
# Reruns the kernel table of notes/benchmarks.md: the kernel benchmarks, 5 repetitions, medians
# of CPU time, with the machine. Usage: bash scripts/kernel_benchmarks.sh [BUILD_DIR]
# (default build; configures and builds pzt_benchmarks there if needed).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
. "$root/scripts/lib.sh"
ensure_built "$root" "$build" pzt_benchmarks pzt_benchmarks
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), $(. /etc/os-release && echo "$PRETTY_NAME"), $(date -u +%F)"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
"$build/pzt_benchmarks" --benchmark_filter='BM_(Hybrid|OpenLoop|SampledData|Kernel|Hysteresis)' \
  --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_out="$out" --benchmark_out_format=json >/dev/null
python3 - "$out" <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))["benchmarks"]
med = {r["run_name"]: r for r in runs if r.get("aggregate_name") == "median"}
unit = {"ns": 1e-3, "us": 1.0, "ms": 1e3}
def us(name): return med[name]["cpu_time"] * unit[med[name]["time_unit"]]
print("| benchmark | CPU time [us] | IAE relative error | steps |")
print("|---|---|---|---|")
for name, r in med.items():
    err = r.get("iae_rel_error"); steps = r.get("steps")
    print(f"| {name} | {us(name):.3g} | {'-' if err is None else f'{err:.2g}'} | "
          f"{'-' if steps is None else int(steps)} |")
def ratio(a, b):
    if a in med and b in med: print(f"{a} / {b}: {us(a) / us(b):.2f}")
ratio("BM_HybridStep80V_1s_DP45", "BM_HybridStep80V_1s")
ratio("BM_HybridStep80V_1s_StiffGains", "BM_HybridStep80V_1s")
ratio("BM_HybridStep80V_1s_StiffGains_DP45", "BM_HybridStep80V_1s_StiffGains")
ratio("BM_HybridStep80V_1s_GainGradient", "BM_HybridStep80V_1s")
ratio("BM_HybridStep80V_1s_GainGradient", "BM_HybridStep80V_1s_DP45")
ratio("BM_HybridStep80V_1s_Ros34", "BM_HybridStep80V_1s_DP45")
ratio("BM_SampledDataHybrid10kHz_1s", "BM_HybridStep80V_1s")
ratio("BM_SampledDataHybrid10kHz_1s_NoTrace", "BM_HybridStep80V_1s")
PY
