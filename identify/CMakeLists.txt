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
    src/prandtl_ishlinskii_model.cpp
    src/linear_projection.cpp
    src/model_selection.cpp
    src/periodic_validation.cpp
    src/fit_types.cpp
    src/log_prediction.cpp
    src/identify.cpp
    src/delay_search.cpp
    src/workflow.cpp
    src/start_solver.cpp
    src/residual_check.cpp
    src/residual_sums.cpp
    src/global_search.cpp
    src/best_fit.cpp
    src/log_cost.cpp
    src/profile_intervals.cpp
    src/uncertainty.cpp
    src/noise_model.cpp
    src/independent_noise.cpp
    src/noise_check.cpp
    src/spectral_lines.cpp
    src/fitted_lines.cpp
    src/line_refit.cpp
    src/misfit.cpp
    src/diagnostics.cpp
    src/fit_json.cpp
  PUBLIC pzt::core pzt::io pzt::models Ceres::ceres
)

add_subdirectory(testing)
