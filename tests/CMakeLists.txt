# pzt_add_test(NAME SOURCES src... LIBS lib...): one GoogleTest executable, registered with CTest
# per test case so that ctest -j spreads them over the cores.
include(GoogleTest)
function(pzt_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main pzt_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    PZT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PZT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

pzt_add_test(core_tests
  SOURCES core/hysteresis_test.cpp core/signals_test.cpp core/mechanics_test.cpp
          core/integrator_test.cpp core/exponential_collocation_test.cpp core/observer_test.cpp
          core/jet_test.cpp core/metrics_test.cpp core/sampled_data_test.cpp core/validation_test.cpp
          core/every_index_test.cpp core/play_operator_test.cpp
  LIBS pzt::core pzt::io Ceres::ceres)
pzt_add_test(io_tests SOURCES io/table_test.cpp io/output_files_test.cpp io/parse_test.cpp
             LIBS pzt::io)
pzt_add_test(thesis_tests SOURCES thesis/thesis_test.cpp thesis/thesis_flow_test.cpp
             LIBS pzt::thesis)
pzt_add_test(boucwen_tests SOURCES models/bouc_wen_oscillator_test.cpp LIBS pzt::models Ceres::ceres)
pzt_add_test(cli_tests SOURCES cli/cli_test.cpp cli/output_options_test.cpp LIBS pzt::core)
add_dependencies(cli_tests pzt)
pzt_add_test(commands_tests SOURCES cli/commands_test.cpp cli/pipeline_gates_test.cpp
             LIBS pzt::commands pzt::identify_testing)
pzt_add_test(tune_tests
  SOURCES tune/budget_test.cpp
          tune/conformance_test.cpp
          tune/objective_test.cpp
          tune/pid_problem_test.cpp
          tune/margins_test.cpp
          tune/robust_test.cpp
          tune/sampled_pid_problem_test.cpp
          tune/sampled_margins_test.cpp
          tune/abandonment_test.cpp
          tune/gains_file_test.cpp
  LIBS pzt::tune pzt::thesis pzt::exporter)
pzt_add_test(identify_tests
  SOURCES identify/log_test.cpp
          identify/cost_test.cpp
          identify/accuracy_test.cpp
          identify/plausibility_test.cpp
          identify/truth_suite_test.cpp
          identify/exponent_test.cpp
          identify/uncertainty_test.cpp
          identify/diagnostics_test.cpp
          identify/profile_intervals_test.cpp
          identify/noise_model_test.cpp
          identify/residual_sums_test.cpp
          identify/fitted_lines_test.cpp
          identify/independent_noise_test.cpp
          identify/impairments_test.cpp
          identify/gaps_test.cpp
          identify/lab_log_test.cpp
          identify/workflow_test.cpp
          cli/identify_cli_test.cpp
  LIBS pzt::identify pzt::identify_testing)
add_dependencies(identify_tests pzt)
pzt_add_test(boucwen_identify_tests SOURCES identify/bouc_wen_model_test.cpp
             LIBS pzt::identify pzt::identify_testing)
pzt_add_test(model_battery_tests SOURCES identify/model_battery_test.cpp
             identify/model_selection_test.cpp LIBS pzt::identify)
pzt_add_test(export_tests SOURCES export/discrete_test.cpp export/formats_test.cpp export/consumers_test.cpp
          export/targets_test.cpp export/schema_test.cpp export/linuxcnc_test.cpp
          export/play_export_test.cpp LIBS pzt::exporter yaml-cpp)
pzt_add_test(bench_tests SOURCES bench/stats_test.cpp bench/sweep_test.cpp bench/sweep_checks_test.cpp bench/cli_bench_test.cpp bench/suite_test.cpp LIBS pzt::sweep)

# The fuzz targets (tests/fuzz) replay their committed seeds in the regular build: each target's
# LLVMFuzzerTestOneInput, built with g++ and linked with replay_main.cpp, must keep its contract
# on every seed. The fuzzing itself (clang, libFuzzer, ASan, UBSan) is scripts/fuzz.sh, outside
# CTest: its build of the instrumented readers is cached in build/fuzz.
foreach(pair fuzz_log_reader:log fuzz_json_readers:json fuzz_runs_csv:runs fuzz_options:options
             fuzz_suite_file:suite fuzz_check_readers:check)
  string(REPLACE ":" ";" pair ${pair})
  list(GET pair 0 target)
  list(GET pair 1 seeds)
  add_executable(${target}_replay fuzz/${target}.cpp fuzz/replay_main.cpp)
  target_link_libraries(${target}_replay PRIVATE pzt::commands pzt_warnings)
  target_include_directories(${target}_replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
  add_test(NAME ${target}_replay
           COMMAND ${target}_replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/seeds/${seeds})
  set_tests_properties(${target}_replay PROPERTIES ENVIRONMENT TMPDIR=${CMAKE_CURRENT_BINARY_DIR})
endforeach()

# The installed CMake package, used by an outside project (tests/package/check.sh).
add_test(NAME InstalledPackageBuildsAnOutsideProject
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/check.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_BINARY_DIR}/package-test)
set_tests_properties(InstalledPackageBuildsAnOutsideProject PROPERTIES TIMEOUT 600)

# The house's rules (docs/architecture.md): rooms include only the rooms below them, no include
# runs back up inside a library, no source file over 450 lines. And every link of the manual
# and the notes resolves.
add_test(NAME ArchitectureRules COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/architecture.py
                                        ${PROJECT_SOURCE_DIR})
add_test(NAME DocLinksResolve COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check_doc_links.py
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
