# pzt_tune: tuners for the stage controller behind one interface (see docs/tune.md).
find_package(NLopt REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian's Ipopt 3.11 ships no CMake package, only ipopt.pc.
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

add_library(pzt_tune
  src/callbacks.cpp
  src/objective.cpp
  src/options.cpp
  src/parameters.cpp
  src/pid_problem.cpp
  src/problem.cpp
  src/registry.cpp
  src/pso.cpp
  src/ga.cpp
  src/nlopt_tuner.cpp
  src/ipopt_tuner.cpp
  src/thesis_flow.cpp
)
add_library(pzt::tune ALIAS pzt_tune)
target_include_directories(pzt_tune PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(pzt_tune PUBLIC cxx_std_17)
target_link_libraries(pzt_tune PUBLIC pzt::core Threads::Threads
                               PRIVATE NLopt::nlopt PkgConfig::IPOPT Ceres::ceres pzt_warnings)
