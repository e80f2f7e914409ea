#!/usr/bin/env bash
# The generated-truth acceptance suite of `pzt identify` (identify/include/pzt/identify/
# truth_suite.hpp; notes/identify-measurements.md, "Acceptance on generated truth"): random stage
# parameters, four excitations, starts at rest / zero-history / a window cut mid-motion, 10 kHz and
# 2 kHz, held (ZOH) inputs, delays, drifts and sensor offsets, each fitted by the default command
# and judged against the truth. Prints one line per case and the verdict; exits 0 when at least
# 95 % of the fits are right and none is confidently wrong.
#
#   scripts/identify_suite.sh [CASES] [SEED] [-- extra pzt_identify_suite options]
#
# CASES defaults to 48, SEED to 1. Example, the same cases from the default start only:
#   scripts/identify_suite.sh 48 1 -- --screening-starts 0
# always searching (no skip when the default start's fit leaves white noise):
#   scripts/identify_suite.sh 48 1 -- --always-search
# the model's own evaluation error on one case (the fit from the truth, 16x shorter RK4 steps):
#   scripts/identify_suite.sh 48 2 -- --only 19 --floor-steps 16
# where the cost is not quadratic: the truth's distance by the Jacobian and the profile
#   scripts/identify_suite.sh 48 2 -- --only 36,41 --truth-profile
# Needs build/pzt_identify_suite (bash scripts/quickstart.sh build).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
run_suite_tool identify_suite.sh pzt_identify_suite "${PZT_IDENTIFY_SUITE:-./build/pzt_identify_suite}" \
  --cases 48 "$@"
