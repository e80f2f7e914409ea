# pzt_identify: Ceres fits of a registered model (the piezo stage by default) to input/output
# logs (pzt identify).
pzt_add_library(pzt_identify pzt::identify
  SOURCES
    src/stage_log.cpp
    src/plausibility.cpp
    src/parameter_spec.cpp
    src/model_registry.cpp
    src/piezo_stage.cpp
    src/bouc_wen_oscillator_model.cpp
    src/periodic_validation.cpp
    src/fit_types.cpp
    src/log_prediction.cpp
    src/identify.cpp
    src/workflow.cpp
    src/start_solver.cpp
    src/global_search.cpp
    src/best_fit.cpp
    src/log_cost.cpp
    src/profile_intervals.cpp
    src/uncertainty.cpp
    src/noise_model.cpp
    src/misfit.cpp
    src/diagnostics.cpp
    src/fit_json.cpp
    src/generate.cpp
    src/truth_suite.cpp
    src/impairments.cpp
  PUBLIC pzt::core Ceres::ceres
)

# Writes the generated logs under datasets/generated (see datasets/generated/README.md).
add_executable(pzt_make_identify_logs tools/make_identify_logs.cpp)
target_link_libraries(pzt_make_identify_logs PRIVATE pzt::identify pzt_warnings)

# The generated-truth acceptance suite (truth_suite.hpp; scripts/identify_suite.sh).
add_executable(pzt_identify_suite tools/identify_suite.cpp)
target_link_libraries(pzt_identify_suite PRIVATE pzt::identify pzt_warnings)

# The impairment suite (impairments.hpp; scripts/identify_impairments.sh).
add_executable(pzt_identify_impairments tools/identify_impairments.cpp)
target_link_libraries(pzt_identify_impairments PRIVATE pzt::identify pzt_warnings)
