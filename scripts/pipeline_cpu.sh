#!/usr/bin/env bash
# The CPU time of the README demo's pipeline part (user + system, the gnuplot children
# included), as docs/export.md#pzt-pipeline quotes it. Usage: scripts/pipeline_cpu.sh [OUT_DIR]
# after a Release build in build/.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-$(mktemp -d)/pi-p885}"
/usr/bin/time -f "pipeline CPU: %U s user + %S s system (%e s wall)" \
  ./build/pzt pipeline datasets/piezo-pi-p885/Model_Vi_Do.dat --input-col 1 --output-col 5 \
  --output-unit um --rate 200 --validate datasets/piezo-pi-p885/Test_Vi_Do_Di.cols1-5.dat \
  --u-limit 0:10 --out "$out" 2>&1 >/dev/null | grep "pipeline CPU"
echo "report: $out/report.md"
