#pragma once
// A start for the fit that needs no guess from the user.
//
// For fixed mechanics and loop shape (beta, gamma) the model's displacement is linear in d
// (h scales with d: its equation is homogeneous in h and alpha d) and in the offset, so those
// two come from a linear least-squares fit of the simulated response with d = 1. That makes a
// small grid cheap: the slow mechanical time constant b/k over 2 sample intervals to 1/20 of the
// log (the fast one 20 times shorter; the thesis stage has 27), then alpha and the saturation
// voltage 1/(beta + gamma) over the input range, with beta = gamma. Parameters with a fixed or
// start value in the spec keep it.

#include <array>
#include <vector>

#include "pzt/identify/log_model.hpp"
#include "pzt/identify/parameter_spec.hpp"
#include "pzt/identify/stage_log.hpp"

namespace pzt::identify {

// Start values of the physical parameters, from the first 10000 samples of the first log.
std::array<double, kPhysicalCount> DefaultStart(const std::vector<StageLog>& logs,
                                                const ParameterSpec& spec,
                                                const ModelOptions& model = {});

}  // namespace pzt::identify
