#!/usr/bin/env bash
# Coverage of pzt identify's 95 % intervals, measured: cases of the generated-truth suite
# (scripts/identify_suite.sh) refitted from the truth on DRAWS fresh noise draws each (the same
# excitation), counting how often the marginal ci95 and the simultaneous (Bonferroni) interval
# of each identifiable parameter contain the truth, and how often all six do at once
# (notes/identify-measurements.md, "Acceptance on generated truth").
#
#   scripts/identify_coverage.sh [CASES] [DRAWS] [SEED]
#
# CASES: comma-separated suite cases, default the six whose intervals missed in the suite
# (12,21,23,34,38,39); DRAWS defaults to 100, SEED (the suite's) to 1. ~1 min on one core.
# Needs build/pzt_identify_suite (bash scripts/quickstart.sh build).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
run_coverage identify_coverage.sh pzt_identify_suite "${PZT_IDENTIFY_SUITE:-./build/pzt_identify_suite}" \
  "${1:-12,21,23,34,38,39}" "${2:-100}" "${3:-1}"
