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
          core/thesis_test.cpp
          core/jet_test.cpp core/metrics_test.cpp core/sampled_data_test.cpp core/validation_test.cpp
          core/table_test.cpp core/output_files_test.cpp core/parse_test.cpp
          core/every_index_test.cpp
  LIBS pzt::core Ceres::ceres)
pzt_add_test(boucwen_tests SOURCES core/bouc_wen_oscillator_test.cpp LIBS pzt::core Ceres::ceres)
pzt_add_test(cli_tests SOURCES cli/cli_test.cpp cli/output_options_test.cpp LIBS pzt::core)
add_dependencies(cli_tests pzt)
pzt_add_test(commands_tests SOURCES cli/commands_test.cpp cli/pipeline_gates_test.cpp
             LIBS pzt::commands)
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
  LIBS pzt::tune pzt::exporter)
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
          identify/impairments_test.cpp
          identify/gaps_test.cpp
          identify/lab_log_test.cpp
          cli/identify_cli_test.cpp
  LIBS pzt::identify)
add_dependencies(identify_tests pzt)
pzt_add_test(boucwen_identify_tests SOURCES identify/bouc_wen_model_test.cpp LIBS pzt::identify)
pzt_add_test(export_tests SOURCES export/discrete_test.cpp export/formats_test.cpp export/gains_file_test.cpp export/consumers_test.cpp
          export/targets_test.cpp export/schema_test.cpp export/linuxcnc_test.cpp LIBS pzt::exporter yaml-cpp)
pzt_add_test(bench_tests SOURCES bench/stats_test.cpp bench/sweep_test.cpp bench/cli_bench_test.cpp bench/suite_test.cpp LIBS pzt::sweep)

# The libFuzzer targets (tests/fuzz), built with clang by scripts/fuzz.sh into build/fuzz and run
# for 10 s each; skipped (exit 77) when clang++ is not installed. scripts/fuzz.sh 600 fuzzes longer.
add_test(NAME fuzz_build COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh 0)
set_tests_properties(fuzz_build PROPERTIES FIXTURES_SETUP pzt_fuzz SKIP_RETURN_CODE 77
  TIMEOUT 1500 ENVIRONMENT PZT_FUZZ_BUILD_DIR=${PROJECT_BINARY_DIR}/fuzz)
foreach(target fuzz_log_reader fuzz_json_readers fuzz_runs_csv fuzz_options fuzz_suite_file
               fuzz_check_readers)
  add_test(NAME ${target} COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh 10 ${target})
  set_tests_properties(${target} PROPERTIES FIXTURES_REQUIRED pzt_fuzz SKIP_RETURN_CODE 77
    TIMEOUT 300 ENVIRONMENT PZT_FUZZ_BUILD_DIR=${PROJECT_BINARY_DIR}/fuzz)
endforeach()

# The installed CMake package, used by an outside project (tests/package/check.sh).
add_test(NAME InstalledPackageBuildsAnOutsideProject
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/check.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_BINARY_DIR}/package-test)
set_tests_properties(InstalledPackageBuildsAnOutsideProject PROPERTIES TIMEOUT 600)
