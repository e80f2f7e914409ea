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
