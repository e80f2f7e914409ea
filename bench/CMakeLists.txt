# pzt_benchmarks: the Google Benchmark suite. Each area adds its source file here.
add_executable(pzt_benchmarks
  kernel_benchmarks.cpp
  identify_benchmarks.cpp
  boucwen_benchmarks.cpp
  tune_benchmarks.cpp
)
target_link_libraries(pzt_benchmarks PRIVATE pzt::core pzt::models pzt::identify pzt::identify_testing pzt::tune pzt::thesis pzt::exporter pzt::commands
                                             benchmark::benchmark
                                             benchmark::benchmark_main pzt_warnings)
# The whole-command tune benchmark runs the CLI's commands in process (cli/commands.hpp).
target_include_directories(pzt_benchmarks PRIVATE ${PROJECT_SOURCE_DIR}/cli)
# The Bouc-Wen benchmarks read the shipped benchmark data.
target_compile_definitions(pzt_benchmarks PRIVATE PZT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The identify benchmarks read the shipped PI P-885.91 log.
target_compile_definitions(pzt_benchmarks PRIVATE PZT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
