# libFuzzer targets for pzt's readers, a project of its own so that only the code under fuzz is
# built with clang's instrumentation. scripts/fuzz.sh configures, builds and runs it; CTest only
# replays the seeds through the targets built plainly (tests/CMakeLists.txt, fuzz_*_replay).
cmake_minimum_required(VERSION 3.18)
project(pzt_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: configure with -DCMAKE_CXX_COMPILER=clang++-14")
endif()
get_filename_component(PZT_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
# identify's parameter spec names its model through the registry, which builds the models' Ceres
# costs: those sources come along, plainly built.
find_package(Ceres 2.0 REQUIRED)
find_package(yaml-cpp REQUIRED)  # export --check reads YAML back
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)  # .mat logs (io/src/mat_table.cpp)

# Coverage for libFuzzer, and the sanitizers that turn silent corruption into a finding.
set(PZT_FUZZ_FLAGS -g -O1 -fno-omit-frame-pointer -fsanitize=address,undefined
                   -fsanitize=float-cast-overflow -fno-sanitize-recover=all)

# The reader sources, instrumented; the rest of the kernel they link against (the simulation
# behind a few names) is built plainly and unoptimised, which keeps the build short.
set(PZT_READER_SOURCES
  ${PZT_ROOT}/io/src/table.cpp
  ${PZT_ROOT}/io/src/parse.cpp
  ${PZT_ROOT}/io/src/json_io.cpp
  ${PZT_ROOT}/core/src/stage.cpp
  ${PZT_ROOT}/core/src/indices.cpp
  ${PZT_ROOT}/identify/src/stage_log.cpp
  ${PZT_ROOT}/identify/src/parameter_spec.cpp
  ${PZT_ROOT}/sweep/src/records.cpp
  ${PZT_ROOT}/sweep/src/runs_csv.cpp
  ${PZT_ROOT}/sweep/src/stats.cpp
  ${PZT_ROOT}/sweep/src/suite.cpp
  ${PZT_ROOT}/export/src/controller_export.cpp
  ${PZT_ROOT}/export/src/render.cpp
  ${PZT_ROOT}/cli/option_checks.cpp)
file(GLOB PZT_CORE_SOURCES CONFIGURE_DEPENDS "${PZT_ROOT}/core/src/*.cpp"
     "${PZT_ROOT}/io/src/*.cpp" "${PZT_ROOT}/models/src/*.cpp"
     "${PZT_ROOT}/identify/src/*.cpp" "${PZT_ROOT}/export/src/*.cpp")
list(APPEND PZT_CORE_SOURCES ${PZT_ROOT}/tune/src/gains_file.cpp)
list(APPEND PZT_CORE_SOURCES ${PZT_ROOT}/sweep/src/summary.cpp)
list(REMOVE_ITEM PZT_CORE_SOURCES ${PZT_READER_SOURCES})
set(PZT_INCLUDES ${PZT_ROOT}/core/include ${PZT_ROOT}/io/include ${PZT_ROOT}/models/include
                 ${PZT_ROOT}/identify/include ${PZT_ROOT}/tune/include
                 ${PZT_ROOT}/sweep/include ${PZT_ROOT}/export/include
                 ${PZT_ROOT}/export/src ${PZT_ROOT}/cli)

add_library(pzt_fuzz_kernel STATIC ${PZT_CORE_SOURCES})
target_compile_options(pzt_fuzz_kernel PRIVATE -O0 -g0)
target_include_directories(pzt_fuzz_kernel PUBLIC ${PZT_INCLUDES})
target_link_libraries(pzt_fuzz_kernel PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Ceres::ceres
                                             yaml-cpp PkgConfig::MATIO)

add_library(pzt_fuzz_readers STATIC ${PZT_READER_SOURCES})
target_compile_options(pzt_fuzz_readers PUBLIC ${PZT_FUZZ_FLAGS} PRIVATE -fsanitize=fuzzer-no-link)
target_link_options(pzt_fuzz_readers PUBLIC ${PZT_FUZZ_FLAGS})
target_link_libraries(pzt_fuzz_readers PUBLIC pzt_fuzz_kernel)

foreach(target fuzz_log_reader fuzz_json_readers fuzz_runs_csv fuzz_options fuzz_suite_file
               fuzz_check_readers)
  add_executable(${target} ${target}.cpp)
  # The models in the kernel call back into the log reader, and the table reader into the
  # kernel's .mat reader: the two archives form a cycle, given to the linker until it closes.
  target_link_libraries(${target} PRIVATE pzt_fuzz_readers pzt_fuzz_kernel
                                          $<TARGET_FILE:pzt_fuzz_readers>
                                          $<TARGET_FILE:pzt_fuzz_kernel> PkgConfig::MATIO)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
