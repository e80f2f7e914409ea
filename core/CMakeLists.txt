pzt_add_library(pzt_core pzt::core
  SOURCES
    src/band_limited_input.cpp
    src/bouc_wen_oscillator.cpp
    src/controller.cpp
    src/decimation_filter.cpp
    src/indices.cpp
    src/json_io.cpp
    src/mat_table.cpp
    src/observer.cpp
    src/output_files.cpp
    src/parse.cpp
    src/ringing.cpp
    src/sampled_data.cpp
    src/signals.cpp
    src/simulation.cpp
    src/stage.cpp
    src/step_metrics.cpp
    src/table.cpp
    src/thesis.cpp
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::MATIO
)
