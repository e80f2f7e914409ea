# pzt_core: the simulation kernel (docs/architecture.md): the stage and its Bouc-Wen plant,
# signals, integrators, observer, feedforward, PID, the hybrid loop, the cost indices and step
# metrics. It reads and writes no files; that is pzt::io.
pzt_add_library(pzt_core pzt::core
  SOURCES
    src/controller.cpp
    src/indices.cpp
    src/observer.cpp
    src/play_operator.cpp
    src/ringing.cpp
    src/sampled_data.cpp
    src/signals.cpp
    src/simulation.cpp
    src/stage.cpp
    src/stage_hysteresis.cpp
    src/step_metrics.cpp
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
)
