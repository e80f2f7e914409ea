# pzt_sweep: tuner comparisons (pzt bench), runs, targets, ERT and reports; see docs/benchmarks.md.
pzt_add_library(pzt_sweep pzt::sweep
  SOURCES
    src/stats.cpp
    src/records.cpp
    src/runs_csv.cpp
    src/plan.cpp
    src/runs_file.cpp
    src/summary.cpp
    src/sweep.cpp
    src/suite.cpp
  PUBLIC pzt::tune pzt::core
)
