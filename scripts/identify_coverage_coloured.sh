#!/usr/bin/env bash
# Interval coverage of `pzt identify` under coloured noise (notes/identify-measurements.md,
# "Impairments"): fits started at the truth of impairment-suite logs
# (identify/testing/include/pzt/identify/testing/impairments.hpp; a random stage and excitation per draw) with
# filtered, 1/f or hum noise, counting how often the marginal and simultaneous 95 % intervals
# contain the truth.
#
#   scripts/identify_coverage_coloured.sh [DRAWS] [SEED] [IMPAIRMENTS]
#
# DRAWS defaults to 20 per impairment, SEED to 1, IMPAIRMENTS to
# filtered-1k,filtered-4k,1/f,faint-1/f,hum,white.
# Needs build/pzt_identify_impairments (cmake --build build --target pzt_identify_impairments).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
run_coverage identify_coverage_coloured.sh pzt_identify_impairments \
  "${PZT_IDENTIFY_IMPAIRMENTS:-./build/pzt_identify_impairments}" \
  "${3:-filtered-1k,filtered-4k,1/f,faint-1/f,hum,white}" "${1:-20}" "${2:-1}"
