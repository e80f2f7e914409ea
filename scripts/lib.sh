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
