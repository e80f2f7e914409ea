# Shared by the measuring scripts: source it, then call its functions.

# ensure_built ROOT BUILD_DIR TARGET BINARY: configures and builds TARGET (Release) in
# BUILD_DIR unless BINARY (a path inside BUILD_DIR) is already there.
ensure_built() {
  local root=$1 build=$2 target=$3 binary=$4
  if [ ! -x "$build/$binary" ]; then
    cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build "$build" -j"$(nproc)" --target "$target" >/dev/null
  fi
}

# require_tool SCRIPT PATH TARGET: exits 2, naming the build command, unless PATH is built.
require_tool() {
  [[ -x "$2" ]] ||
    { echo "$1: $2 not built (cmake --build build --target $3)" >&2; exit 2; }
}

# print_machine: the line that heads every measurement (cores and CPU model).
print_machine() {
  echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
}

# run_suite_tool SCRIPT TARGET BINARY COUNT_FLAG COUNT_DEFAULT [COUNT [SEED [-- EXTRA...]]]:
# what the suite scripts share: COUNT (default COUNT_DEFAULT) and SEED (default 1) from the
# command line, the machine line, then BINARY COUNT_FLAG COUNT --seed SEED EXTRA...
run_suite_tool() {
  local script=$1 target=$2 binary=$3 count_flag=$4 count_default=$5
  shift 5
  local count="${1:-$count_default}" seed="${2:-1}"
  shift $(($# >= 2 ? 2 : $#))
  [[ "${1:-}" == "--" ]] && shift
  require_tool "$script" "$binary" "$target"
  print_machine
  "$binary" "$count_flag" "$count" --seed "$seed" "$@"
}

# run_coverage SCRIPT TARGET BINARY ONLY DRAWS SEED: the coverage scripts' run of BINARY's
# interval coverage over ONLY (cases or impairments), DRAWS noise draws each, seeded.
run_coverage() {
  require_tool "$1" "$3" "$2"
  print_machine
  "$3" --only "$4" --coverage "$5" --seed "$6"
}
