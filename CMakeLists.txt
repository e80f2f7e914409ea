cmake_minimum_required(VERSION 3.18)
project(pzt VERSION 0.1.0 LANGUAGES CXX)

# Every dependency comes from Debian's packages; nothing is downloaded at configure time.
option(PZT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PZT_BUILD_BENCHMARKS "Build the Google Benchmark executable pzt_benchmarks" ON)
option(PZT_BUILD_PYTHON "Build the Python module pzt (python/, pybind11)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The program ends up at build/pzt, next to pzt_benchmarks.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.0 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# Debian's libmatio (MATLAB .mat logs) ships no CMake package, only matio.pc.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
include(GNUInstallDirs)

add_library(pzt_warnings INTERFACE)
target_compile_options(pzt_warnings INTERFACE -Wall -Wextra -Wpedantic)

# pzt_add_library(NAME ALIAS SOURCES src... [PUBLIC libs...] [PRIVATE libs...]): one library per
# folder, headers under include/, C++17, the project's warnings.
function(pzt_add_library name alias)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(${name} ${ARG_SOURCES})
  add_library(${alias} ALIAS ${name})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${name} PUBLIC cxx_std_17)
  # The warnings are the project's own: an installed library does not pass them on.
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE}
                        $<BUILD_INTERFACE:pzt_warnings>)
endfunction()

# The rooms, lower first (docs/architecture.md says what each may include).
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(models)
add_subdirectory(identify)
add_subdirectory(tune)
add_subdirectory(thesis)
add_subdirectory(export)
add_subdirectory(sweep)
add_subdirectory(cli)
include(cmake/install.cmake)

if(PZT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()

if(PZT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# After the tests: its pytest suite registers with CTest.
if(PZT_BUILD_PYTHON)
  add_subdirectory(python)
endif()
