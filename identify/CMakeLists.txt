# pzt_identify: Ceres fits of the stage model to voltage/displacement logs (pzt identify).
add_library(pzt_identify
  src/stage_log.cpp
  src/parameter_spec.cpp
  src/default_start.cpp
  src/identify.cpp
  src/log_cost.cpp
  src/uncertainty.cpp
  src/fit_json.cpp
  src/generate.cpp
)
add_library(pzt::identify ALIAS pzt_identify)
target_include_directories(pzt_identify PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(pzt_identify PUBLIC cxx_std_17)
target_link_libraries(pzt_identify PUBLIC pzt::core Ceres::ceres PRIVATE pzt_warnings)

# Writes the generated logs under datasets/generated (see datasets/generated/README.md).
add_executable(pzt_make_identify_logs tools/make_identify_logs.cpp)
target_link_libraries(pzt_make_identify_logs PRIVATE pzt::identify pzt_warnings)
