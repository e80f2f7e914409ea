# pzt_thesis: the 2013 thesis' stage, controller, published figures and its tuning flow
# (docs/model.md), in one place: pzt reproduce and the tests compare against them.
pzt_add_library(pzt_thesis pzt::thesis
  SOURCES
    src/thesis.cpp
    src/thesis_flow.cpp
  PUBLIC pzt::core pzt::tune
)
