# pzt_tune: tuners for the stage controller behind one interface (see docs/tune.md).
find_package(NLopt REQUIRED)
# Debian 12: libpagmo-dev 2.18 (CMA-ES, xNES, ... for the benchmarks; see pagmo_tuner.hpp).
find_package(pagmo REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian's Ipopt 3.11 ships no CMake package, only ipopt.pc.
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

pzt_add_library(pzt_tune pzt::tune
  SOURCES
    src/callbacks.cpp
    src/objective.cpp
    src/options.cpp
    src/parameters.cpp
    src/pid_problem.cpp
    src/loop_margins.cpp
    src/sampled_margins.cpp
    src/robust_problem.cpp
    src/sampled_pid_problem.cpp
    src/problem.cpp
    src/registry.cpp
    src/pso.cpp
    src/ga.cpp
    src/nlopt_tuner.cpp
    src/ipopt_tuner.cpp
    src/pagmo_tuner.cpp
    src/observer_pid_problem.cpp
    src/gains_file.cpp
    src/tune_record.cpp
  PUBLIC pzt::core pzt::io Threads::Threads
  PRIVATE NLopt::nlopt PkgConfig::IPOPT Ceres::ceres Pagmo::pagmo
)
