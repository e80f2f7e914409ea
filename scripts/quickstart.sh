#!/usr/bin/env bash
# The README's two commands. Installs the Debian packages pzt needs (only the missing ones),
# configures a Release build in build/, builds, then:
#   quickstart.sh demo [pzt reproduce options]   pzt's main job on shipped data -> results/
#   quickstart.sh test                           the whole test suite (CTest)
#   quickstart.sh build                          just install and build
set -euo pipefail
cd "$(dirname "$0")/.."

action="${1:-}"
case "$action" in
  demo | test | build) shift ;;
  *) echo "usage: $0 demo|test|build" >&2; exit 2 ;;
esac

packages=(cmake g++ make pkg-config libeigen3-dev libceres-dev libnlopt-cxx-dev coinor-libipopt-dev
          libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev libyaml-cpp-dev
          gnuplot-nox)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "quickstart: installing ${missing[*]}" >&2
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  if ! $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"; then
    $sudo apt-get update -q
    $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
  fi
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"

case "$action" in
  demo) ./build/pzt reproduce --out results --json results/reproduce.json "$@" ;;
  test) ctest --test-dir build --output-on-failure -j"$(nproc)" ;;
  build) ;;
esac
