#!/usr/bin/env bash
# The README's two commands. Installs the Debian packages pzt needs (only the missing ones),
# configures a Release build in build/, builds, then:
#   quickstart.sh demo                           pzt's main job on the shipped PI P-885.91 log
#                                                (identify, tune, export, verify, report) and the
#                                                thesis reproduction -> results/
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
          libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev libyaml-cpp-dev libmatio-dev
          gnuplot-nox libpagmo-dev octave octave-control  # octave: the MATLAB export test
          linuxcnc-uspace linuxcnc-uspace-dev python3-yaml python3-scipy  # export consumer tests
          pybind11-dev python3-dev python3-numpy python3-pytest  # the Python module (python/)
          python3-matplotlib)  # docs/python.md's example, run by python/tests/test_example.py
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

# ccache, where it is installed (it is not required), makes rebuilds of a fresh clone fast.
launcher=()
command -v ccache >/dev/null && [ -z "${CMAKE_CXX_COMPILER_LAUNCHER:-}" ] &&
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "${launcher[@]}"
cmake --build build -j"$(nproc)"

case "$action" in
  demo)
    ./build/pzt pipeline datasets/piezo-pi-p885/Model_Vi_Do.dat --input-col 1 --output-col 5 \
      --output-unit um --rate 200 --validate datasets/piezo-pi-p885/Test_Vi_Do_Di.cols1-5.dat \
      --u-limit 0:10 --force --out results/pi-p885 "$@"
    ./build/pzt reproduce --force --out results/thesis
    echo "quickstart: read results/pi-p885/report.md; the thesis reproduction is in results/thesis"
    ;;
  test) ctest --test-dir build --output-on-failure -j"$(nproc)" ;;
  build) ;;
esac
