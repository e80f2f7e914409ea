#!/usr/bin/env bash
# The accuracy sweeps of expcol at the default tolerance, on gains and stages the thesis did
# not use (the test's comment says how they are drawn):
#   values     the indices against a tolerance-1e-12 Dormand-Prince run on random stages,
#              gains and step references (docs/model.md#the-integrator; 400 cases)
#   gradients  the Jet gradient of the IAE with respect to the gains against central
#              differences of tolerance-1e-12 runs (docs/benchmarks.md#kernel; 24 cases)
# Usage: bash scripts/integrator_sweep.sh [BUILD_DIR] [CASES] [values|gradients]
#        (default build, 400 or 24 cases, values)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
kind=${3:-values}
. "$root/scripts/lib.sh"
ensure_built "$root" "$build" core_tests tests/core_tests
case "$kind" in
  values) export PZT_EXPCOL_SWEEP_CASES=${2:-400} test=RandomStagesAndGainsMatchTheReference ;;
  gradients)
    export PZT_EXPCOL_GRADIENT_CASES=${2:-24} test=JetGradientsOnRandomGainsMatchCentralDifferences
    ;;
  *) echo "integrator_sweep.sh: the third argument is values or gradients, not '$kind'" >&2; exit 2 ;;
esac
"$build/tests/core_tests" --gtest_filter="core_ExponentialCollocation.$test" |
  grep -E 'sweep|OK|FAILED|Failure|case'
