#!/usr/bin/env bash
# Builds pzt's libFuzzer targets (tests/fuzz) with clang, ASan and UBSan, and runs each on a
# seed corpus (tests/fuzz/seeds plus the heads of the logs and the JSON files in datasets/).
#   scripts/fuzz.sh [SECONDS] [TARGET...]   SECONDS per target, default 60; 0 = build only
#                                           targets: fuzz_log_reader fuzz_json_readers fuzz_runs_csv
#                                           fuzz_options fuzz_suite_file fuzz_check_readers
# Exit 0 when nothing was found, 1 on a finding (the input is saved as
# $PZT_FUZZ_BUILD_DIR/artifacts/TARGET-crash-*; rerun it with `BUILD/TARGET FILE`, then make it a
# regression test), 77 when clang++ is not installed.
# PZT_FUZZ_BUILD_DIR (default build/fuzz) holds the build and the growing corpus.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
targets=("$@")
((${#targets[@]})) || targets=(fuzz_log_reader fuzz_json_readers fuzz_runs_csv fuzz_options
                               fuzz_suite_file fuzz_check_readers)
build="${PZT_FUZZ_BUILD_DIR:-build/fuzz}"

clang=""
for c in clang++-14 clang++; do command -v "$c" >/dev/null && { clang="$c"; break; }; done
if [ -z "$clang" ]; then
  echo "fuzz.sh: SKIPPED: no clang++ (apt-get install clang-14 libfuzzer-14-dev)" >&2
  exit 77
fi
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# One build at a time: CTest starts the targets in parallel after the build fixture.
mkdir -p "$build"
build=$(cd "$build" && pwd)
exec 8>"$build/.lock"
flock 8
cmake -S tests/fuzz -B "$build" -DCMAKE_CXX_COMPILER="$clang" -DCMAKE_BUILD_TYPE=None \
  "${launcher[@]}" >/dev/null
cmake --build "$build" -j"$(nproc)" --target "${targets[@]}" >"$build/build.log" 2>&1 ||
  { tail -40 "$build/build.log"; echo "fuzz.sh: build failed" >&2; exit 1; }
flock -u 8
[ "$seconds" = 0 ] && { echo "fuzz.sh: built ${targets[*]} in $build"; exit 0; }

# Seeds: the committed cases, and real files from datasets/ (logs cut to their first lines).
seed_dir() {
  local target="$1" dir="$build/seeds/$1"
  rm -rf "$dir" && mkdir -p "$dir"
  case "$target" in
    fuzz_log_reader)
      cp tests/fuzz/seeds/log/* "$dir/"
      find datasets -name '*.csv' -o -name '*.dat' | while read -r f; do
        head -c 2000 "$f" >"$dir/$(echo "$f" | tr / _)"
      done ;;
    fuzz_json_readers)
      cp tests/fuzz/seeds/json/* "$dir/"
      find datasets -name '*.json' -size -20k | while read -r f; do cp "$f" "$dir/$(echo "$f" | tr / _)"; done ;;
    fuzz_runs_csv) cp tests/fuzz/seeds/runs/* "$dir/" ;;
    fuzz_options) cp tests/fuzz/seeds/options/* "$dir/" ;;
    fuzz_suite_file)
      cp tests/fuzz/seeds/suite/* "$dir/"
      cp datasets/suites/*.json "$dir/" ;;
    fuzz_check_readers) cp tests/fuzz/seeds/check/* "$dir/" ;;
  esac
  echo "$dir"
}

status=0
mkdir -p "$build/artifacts"
for t in "${targets[@]}"; do
  seeds=$(seed_dir "$t")
  corpus="$build/corpus/$t"
  mkdir -p "$corpus"
  echo "fuzz.sh: $t for $seconds s" >&2
  if ! (cd "$build" && TMPDIR="$build" "./$t" -max_total_time="$seconds" -timeout=10 \
        -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
        -artifact_prefix="artifacts/$t-" "corpus/$t" "$seeds") >"$build/$t.log" 2>&1; then
    tail -60 "$build/$t.log"
    echo "fuzz.sh: FINDING in $t: see $build/artifacts/ and $build/$t.log" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$build/$t.log" | tr '\n' ' ' >&2
    echo >&2
  fi
done
exit $status
