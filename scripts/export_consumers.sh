#!/usr/bin/env bash
# Reruns docs/export.md's claims about the exports in their consumers: the MATLAB file in GNU
# Octave (response, a loop built from its description, margin(C * G)), the YAML files in PyYAML
# (YAML 1.1), the ros2 file against pid_controller's schema and control_toolbox's checks, the
# linuxcnc file in LinuxCNC's pid.so beside an existing pid load and the hybrid component under
# halrun, the C header under gcc and g++, the humble law against an independent transcription,
# and the discrete back-calculation converging to the continuous one.
# Usage: bash scripts/export_consumers.sh   (needs build/tests/export_tests; ~1 minute)
set -euo pipefail
cd "$(dirname "$0")/.."
tests=build/tests/export_tests
[ -x "$tests" ] || cmake --build build -j2 --target export_tests
filter='export_ConsumerTest.*:export_HalTest.*:export_Ros2Schema.*:export_ExportTest.CHeaderCompilesAndMatchesTheLibrary'
filter+=':export_Ros2Law.HumbleWithAntiWindupMatchesTheIndependentLawInClosedLoop'
filter+=':export_DiscreteController.BackCalculationConvergesToTheContinuousLoopAsTsShrinks'
"$tests" --gtest_filter="$filter" 2>&1 | grep -E '^\[( +OK|  FAILED|  PASSED|  SKIPPED) ' | sort -u
