# pzt_identify_testing: logs generated with known truth, the random-stage acceptance suite and
# the sensor impairments (docs/identify.md), for tests, benchmarks and scripts; pzt itself does
# not link it.
pzt_add_library(pzt_identify_testing pzt::identify_testing
  SOURCES
    src/generate.cpp
    src/truth_suite.cpp
    src/impairments.cpp
  PUBLIC pzt::identify
)

# Writes the generated logs under datasets/generated (see datasets/generated/README.md).
add_executable(pzt_make_identify_logs tools/make_identify_logs.cpp)
target_link_libraries(pzt_make_identify_logs PRIVATE pzt::identify_testing pzt_warnings)

# The generated-truth acceptance suite (truth_suite.hpp; scripts/identify_suite.sh).
add_executable(pzt_identify_suite tools/identify_suite.cpp)
target_link_libraries(pzt_identify_suite PRIVATE pzt::identify_testing pzt_warnings)

# The impairment suite (impairments.hpp; scripts/identify_impairments.sh).
add_executable(pzt_identify_impairments tools/identify_impairments.cpp)
target_link_libraries(pzt_identify_impairments PRIVATE pzt::identify_testing pzt_warnings)
