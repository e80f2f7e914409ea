find_package(yaml-cpp REQUIRED)

add_library(pzt_export
  src/c_header.cpp
  src/controller_export.cpp
  src/discrete.cpp
  src/render.cpp
  src/verify.cpp
)
add_library(pzt::exporter ALIAS pzt_export)
target_include_directories(pzt_export PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(pzt_export PUBLIC cxx_std_17)
target_link_libraries(pzt_export PUBLIC pzt::core PRIVATE yaml-cpp pzt_warnings)
