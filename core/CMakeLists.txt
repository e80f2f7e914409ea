add_library(pzt_core
  src/controller.cpp
  src/indices.cpp
  src/json_io.cpp
  src/observer.cpp
  src/sampled_data.cpp
  src/signals.cpp
  src/simulation.cpp
  src/stage.cpp
  src/step_metrics.cpp
  src/table.cpp
  src/thesis.cpp
)
add_library(pzt::core ALIAS pzt_core)
target_include_directories(pzt_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(pzt_core PUBLIC cxx_std_17)
target_link_libraries(pzt_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
                               PRIVATE pzt_warnings)
