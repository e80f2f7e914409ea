#!/usr/bin/env bash
# Reruns the command behind every measured table of docs/ and notes/, printing its output under a
# header naming the machine (CPU, cores, load, compiler, commit), so that any figure in the docs
# can be regenerated and compared, and its machine stated. Timings from a loaded machine differ:
# compare them as ratios against the baseline of the same run, as the docs do.
#   scripts/doc_tables.sh --list         the tables: name, page and section, command
#   scripts/doc_tables.sh [NAME...]      run them (default: all; the sweeps take minutes)
# Not here: notes/identify-measurements.md's accuracy table of the thesis stage, whose bounds
# tests/identify/accuracy_test.cpp asserts without printing the figures. Needs a Release build in build/ (bash scripts/quickstart.sh build). Scratch files go to
# build/doc-tables/.
set -euo pipefail
cd "$(dirname "$0")/.."
out=build/doc-tables
pzt=build/pzt
bm=build/pzt_benchmarks
pi=datasets/piezo-pi-p885

# name | where the table is | command
tables=(
  "reproduce|docs/usage.md#pzt-reproduce|$pzt reproduce"
  "kernel|notes/benchmarks.md#kernel|bash scripts/kernel_benchmarks.sh"
  "integrator-sweep|docs/model.md#the-integrator|bash scripts/integrator_sweep.sh build 400"
  "gradient-sweep|notes/benchmarks.md#kernel|bash scripts/integrator_sweep.sh build 24 gradients"
  "tuners|notes/benchmarks.md#tuner-comparison|$pzt bench --tuners pso,ga,nlopt:GN_DIRECT_L,nlopt:LN_BOBYQA,ipopt --indices iae,ise,itae,itse,itse+ae --seeds 10 --budget 400 --no-plots --quiet --out $out/bench-tuners && cat $out/bench-tuners/report.md"
  "identify-speed|notes/identify-measurements.md#speed-benchidentify_benchmarkscpp|$bm --benchmark_filter='Identify|Cost'"
  "identify-pi|docs/identify.md#example-the-pi-p-88591-stage-datasetspiezo-pi-p885-mit-aye--ang-2018|$pzt identify $pi/Model_Vi_Do.dat --input-col 1 --output-col 5 --output-unit um --rate 200 --validate $pi/Test_Vi_Do_Di.cols1-5.dat --force --out $out/pi-fit.json"
  "identify-pi-exponent|notes/identify-measurements.md#pi-p-88591-scriptsidentify_pish|bash scripts/identify_pi.sh"
  "identify-suite|notes/identify-measurements.md#acceptance-on-generated-truth-scriptsidentify_suitesh|bash scripts/identify_suite.sh 48 1"
  "identify-coverage|notes/identify-measurements.md#acceptance-on-generated-truth-scriptsidentify_suitesh|bash scripts/identify_coverage.sh"
  "tune-thesis|docs/tune.md (tune-thesis, no voltage limit)|$pzt tune-thesis --threads 2 --quiet"
  "tune-thesis-limited|docs/tune.md (tune-thesis, real amplifier)|$pzt tune-thesis --threads 2 --quiet --u-limit=-30:150"
  "tune-speed|notes/tune.md#speed|$bm --benchmark_filter=Pso --benchmark_repetitions=5 --benchmark_report_aggregates_only=true"
)

machine() {
  echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores," \
    "$(free -g | awk '/Mem:/ {print $2}') GB; load average $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "system: $(. /etc/os-release && echo "$PRETTY_NAME"), $(c++ --version | head -1)," \
    "build type $(grep -m1 CMAKE_BUILD_TYPE:STRING build/CMakeCache.txt 2>/dev/null | cut -d= -f2)"
  echo "commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)$(git diff --quiet 2>/dev/null || echo ' (modified)'), $(date -u '+%Y-%m-%d %H:%M UTC')"
}

if [ "${1:-}" = "--list" ]; then
  for t in "${tables[@]}"; do IFS='|' read -r name where command <<<"$t"; printf '%-20s %s\n%20s   %s\n' "$name" "$where" "" "$command"; done
  exit 0
fi
[ -x "$pzt" ] || { echo "doc_tables.sh: build first: bash scripts/quickstart.sh build" >&2; exit 2; }
mkdir -p "$out"
wanted=("$@")
status=0
for t in "${tables[@]}"; do
  IFS='|' read -r name where command <<<"$t"
  if ((${#wanted[@]})) && [[ ! " ${wanted[*]} " =~ " $name " ]]; then continue; fi
  echo "=== $name: $where"
  machine
  echo "\$ $command"
  start=$(date +%s)
  bash -c "$command" || { echo "doc_tables.sh: '$name' failed" >&2; status=1; }
  echo "($(( $(date +%s) - start )) s wall)"
  echo
done
exit $status
