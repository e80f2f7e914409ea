# pzt_io: files (docs/architecture.md): number parsing with located messages, tables (CSV, text,
# MATLAB .mat through libmatio), JSON forms of the kernel's types, signal specs, and output
# files written atomically.
pzt_add_library(pzt_io pzt::io
  SOURCES
    src/parse.cpp
    src/table.cpp
    src/mat_table.cpp
    src/output_files.cpp
    src/json_io.cpp
    src/play_stage_json.cpp
    src/signal_spec.cpp
    src/memory_limit.cpp
  PUBLIC pzt::core nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::MATIO
)
