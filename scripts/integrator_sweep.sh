#!/usr/bin/env bash
# The accuracy sweep of docs/model.md#the-integrator: expcol at the default tolerance against a
# tolerance-1e-12 Dormand-Prince run on random stages, gains and step references (400 cases).
# Usage: bash scripts/integrator_sweep.sh [BUILD_DIR] [CASES]   (default build, 400)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
if [ ! -x "$build/tests/core_tests" ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build" -j"$(nproc)" --target core_tests >/dev/null
fi
PZT_EXPCOL_SWEEP_CASES=${2:-400} "$build/tests/core_tests" \
  --gtest_filter='ExponentialCollocation.RandomStagesAndGainsMatchTheReference' | grep -E 'sweep|OK|FAILED|Failure|case'
