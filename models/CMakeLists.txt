# pzt_models: plant systems beside the kernel's hybrid loop (docs/architecture.md): the stage
# alone driven by a logged voltage (what identification integrates) and the Bouc-Wen oscillator
# benchmark with its input and decimation filter.
pzt_add_library(pzt_models pzt::models
  SOURCES
    src/band_limited_input.cpp
    src/bouc_wen_oscillator.cpp
    src/decimation_filter.cpp
  PUBLIC pzt::core pzt::io
)
