find_package(yaml-cpp REQUIRED)

pzt_add_library(pzt_export pzt::exporter
  SOURCES
    src/c_header.cpp
    src/controller_export.cpp
    src/discrete.cpp
    src/export_job.cpp
    src/formats.cpp
    src/python.cpp
    src/readers.cpp
    src/render.cpp
    src/targets.cpp
    src/target_tuning.cpp
    src/verify.cpp
  PUBLIC pzt::core pzt::io pzt::tune
  PRIVATE yaml-cpp
)
