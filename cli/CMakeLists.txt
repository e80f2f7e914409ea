# The pzt command-line program: one file per subcommand, registered in actions.cpp. The
# commands are a library (pzt::commands) so that the pipeline runs them in-process and tests
# call them; the program is main.cpp alone.
set(PZT_COMMAND_SOURCES
  actions.cpp
  command_help.cpp
  option_checks.cpp
  output_policy.cpp
  log_read_options.cpp
  loop_options.cpp
  step_options.cpp
  plot.cpp
  cmd_simulate.cpp
  simulate_oscillator.cpp
  cmd_reproduce.cpp
  cmd_identify.cpp
  model_selection_report.cpp
  cmd_tune.cpp
  cmd_export.cpp
  cmd_pipeline.cpp
  pipeline.cpp
  pipeline_report.cpp
  pipeline_gates.cpp
  pipeline_plots.cpp
  cmd_bench.cpp
  bench_suite.cpp
  bench_best.cpp
  bench_plots.cpp
  tune_options.cpp
  tune_target.cpp
  tune_thesis.cpp
)
add_library(pzt_commands STATIC ${PZT_COMMAND_SOURCES})
add_library(pzt::commands ALIAS pzt_commands)
target_include_directories(pzt_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pzt_commands
  PUBLIC pzt::core pzt::io pzt::models pzt::tune pzt::thesis pzt::identify pzt::exporter CLI11::CLI11
  PRIVATE pzt_warnings)
find_package(yaml-cpp REQUIRED)
target_link_libraries(pzt_commands PRIVATE yaml-cpp)  # the pipeline's recipe.yaml
target_link_libraries(pzt_commands PUBLIC pzt::sweep)  # for pzt bench
# pzt bench --suite NAME finds datasets/suites/NAME.json in the source tree from a build tree.
target_compile_definitions(pzt_commands PRIVATE PZT_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")

add_executable(pzt main.cpp)
target_link_libraries(pzt PRIVATE pzt::commands pzt_warnings)
