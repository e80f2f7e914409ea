# pzt_sweep: tuner comparisons (pzt bench), runs, targets, ERT and reports; see docs/benchmarks.md.
pzt_add_library(pzt_sweep pzt::sweep
  SOURCES
    stats.cpp
    records.cpp
    plan.cpp
    runs_file.cpp
    summary.cpp
    sweep.cpp
    suite.cpp
  PUBLIC pzt::tune pzt::core
)
