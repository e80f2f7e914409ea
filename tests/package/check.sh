#!/usr/bin/env bash
# Installs the build tree into a fresh prefix, builds tests/package/consumer (an outside project
# that says find_package(pzt)) against it, runs the consumer and the installed program.
# Usage: tests/package/check.sh BUILD_DIR WORK_DIR
set -euo pipefail
build="$1"
work="$2"
here="$(cd "$(dirname "$0")" && pwd)"
rm -rf "$work"
mkdir -p "$work"
# On a failure, show the log of the step that failed.
step_log=""
trap '[ -n "$step_log" ] && [ -f "$step_log" ] && tail -n 40 "$step_log" >&2' ERR
step_log="$work/install.log"
cmake --install "$build" --prefix "$work/prefix" >"$step_log"
test -f "$work/prefix/lib/cmake/pzt/pztConfig.cmake"
test -f "$work/prefix/lib/cmake/pzt/pztConfigVersion.cmake"
# Internal headers stay behind: only include/pzt/<library>/ is installed.
if find "$work/prefix/include" -name '*.hpp' | grep -v '/include/pzt/' | grep -q .; then
  echo "check.sh: headers installed outside include/pzt/" >&2
  exit 1
fi
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
step_log="$work/configure.log"
cmake -S "$here/consumer" -B "$work/consumer" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" "${launcher[@]}" >"$step_log" 2>&1
step_log="$work/build.log"
cmake --build "$work/consumer" -j"$(nproc)" >"$step_log" 2>&1
step_log=""
"$work/consumer/pzt_consumer"
"$work/prefix/bin/pzt" --help >/dev/null
# A version the package does not promise (1.0 against 0.1.x) is refused.
if cmake -S "$here/consumer" -B "$work/too-new" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DPZT_WANTED_VERSION=1.0 >"$work/too-new.log" 2>&1; then
  echo "check.sh: find_package(pzt 1.0) succeeded against 0.1" >&2
  exit 1
fi
echo "check.sh: installed package usable from an outside project"
