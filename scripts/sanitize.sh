#!/usr/bin/env bash
# The whole test suite under AddressSanitizer and UndefinedBehaviorSanitizer, built with clang:
# -fsanitize=address,undefined plus float-divide-by-zero (a float division by zero is defined
# in IEEE arithmetic, so UBSan leaves it out by default; pzt never means one) and
# float-cast-overflow (a double too large for the integer it is cast to). Any report aborts the
# test that caused it. Usage:
#   scripts/sanitize.sh [CTEST_ARGS...]     e.g. scripts/sanitize.sh -R '^Thesis'
#   PZT_SANITIZE_TARGETS="core_tests" scripts/sanitize.sh    build (and test) only those targets
# Build in build-sanitize/ (PZT_SANITIZE_BUILD_DIR). Duration: notes/testing.md#sanitizers.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${PZT_SANITIZE_BUILD_DIR:-build-sanitize}"
clang=""
for c in clang++-14 clang++; do command -v "$c" >/dev/null && { clang="$c"; break; }; done
[ -n "$clang" ] || { echo "sanitize.sh: needs clang++ (apt-get install clang-14)" >&2; exit 2; }
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
flags="-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined,float-divide-by-zero"
flags+=" -fsanitize=float-cast-overflow -fno-sanitize-recover=all"
start=$(date +%s)
cmake -S . -B "$build" -DCMAKE_CXX_COMPILER="$clang" -DCMAKE_BUILD_TYPE=None \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DPZT_BUILD_BENCHMARKS=OFF "${launcher[@]}" >/dev/null
targets=()
for t in ${PZT_SANITIZE_TARGETS:-}; do targets+=(--target "$t"); done
cmake --build "$build" -j"$(nproc)" "${targets[@]}"
built=$(date +%s)
# halt_on_error: the first report fails the test; the system libraries (Ceres, glog, Ipopt) are
# not instrumented, and their allocations at exit are not pzt's leaks.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=0:strict_string_checks=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
# The fuzz tests build their own instrumented binaries; scripts/fuzz.sh runs them.
if [ -n "${PZT_SANITIZE_TARGETS:-}" ]; then
  for t in $PZT_SANITIZE_TARGETS; do "$build/tests/$t" --gtest_brief=1; done
else
  ctest --test-dir "$build" -j"$(nproc)" --output-on-failure -E '^fuzz_' "$@"
fi
end=$(date +%s)
echo "sanitize.sh: build $((built - start)) s, tests $((end - built)) s on $(nproc) cores" \
  "($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'))"
