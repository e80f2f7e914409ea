# The pzt command-line program; one file per subcommand, registered in main.cpp.
add_executable(pzt
  main.cpp
  actions.cpp
  loop_options.cpp
  plot.cpp
  cmd_simulate.cpp
  simulate_oscillator.cpp
  cmd_reproduce.cpp
  cmd_identify.cpp
  cmd_tune.cpp
  cmd_export.cpp
  cmd_pipeline.cpp
  cmd_bench.cpp
  bench_suite.cpp
  tune_options.cpp
  tune_target.cpp
  tune_thesis.cpp
)
target_link_libraries(pzt PRIVATE pzt::core pzt::tune pzt::identify pzt::exporter CLI11::CLI11 pzt_warnings)
target_link_libraries(pzt PRIVATE pzt::sweep)  # bench/sweep, for pzt bench
# pzt bench --suite NAME finds datasets/suites/NAME.json in the source tree from a build tree.
target_compile_definitions(pzt PRIVATE PZT_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")
