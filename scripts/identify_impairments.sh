#!/usr/bin/env bash
# The impairment suite of `pzt identify` (identify/testing/include/pzt/identify/testing/impairments.hpp;
# docs/identify.md, "What to expect"; notes/identify-measurements.md, "Impairments"): logs
# generated with known truth and one thing real sensors and stacks do (filtered and 1/f noise,
# quantisation, hum, spikes, drift, delay, creep, clipping, jittered, dropped and missing rows),
# several draws each, fitted by the default command (or the remedy the case names) and judged:
# right, honest, confidently wrong, false alarm. Exits 0 when none is confidently wrong and at most
# 2 % are false alarms.
#
#   scripts/identify_impairments.sh [DRAWS] [SEED] [-- extra pzt_identify_impairments options]
#
# DRAWS defaults to 6, SEED to 1. Examples: the table for docs/identify.md and notes/,
#   scripts/identify_impairments.sh 6 1 -- --markdown
# two impairments only:
#   scripts/identify_impairments.sh 6 1 -- --only filtered-1k,creep-0.15%
# Needs build/pzt_identify_impairments (cmake --build build --target pzt_identify_impairments).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
run_suite_tool identify_impairments.sh pzt_identify_impairments \
  "${PZT_IDENTIFY_IMPAIRMENTS:-./build/pzt_identify_impairments}" --draws 6 "$@"
