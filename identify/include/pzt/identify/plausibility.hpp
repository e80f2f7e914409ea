#pragma once
// Is a fit plausible for its model in the units its logs declared? A time column in ms
// labelled t_s fits as well as the right one, with a mass 1e6 times too large; a displacement
// in um labelled m gives d 1e6 times too large. The residual cannot tell; these rules can.
// Each failed rule is one warning naming the value, the rule and the likely unit mistake:
//   - sample rate of every log >= 50 Hz (a 10 kHz log with its time in ms reads as 10 Hz);
//   - natural frequency sqrt(k/m) / 2 pi within 1 Hz .. 1 MHz (piezo stages: ~50 Hz .. 50 kHz);
//   - |d| within 1e-10 .. 1e-3 m/V (stacks: ~1e-9 .. 1e-5 m/V);
//   - peak |displacement| of every log <= 1 cm (piezo strokes are below 1 mm).

#include <string>
#include <vector>

#include "pzt/core/stage.hpp"
#include "pzt/identify/model.hpp"
#include "pzt/identify/stage_log.hpp"

namespace pzt::identify {

// Refuses (InputError) a log whose input column declares the other quantity than the model's
// input, e.g. u_N (a force) for the piezo stage, which is driven by a voltage.
void CheckInputUnits(const Model& model, const std::vector<StageLog>& logs);

std::vector<std::string> ImplausibleUnitWarnings(const StageParams& fitted,
                                                 const std::vector<StageLog>& logs);
// The Bouc-Wen oscillator's rules (structures, dampers, bearings: strokes up to tens of cm):
// the sample rate of every log >= 1 Hz and its peak |displacement| <= 1 m.
std::vector<std::string> ImplausibleOscillatorUnitWarnings(const std::vector<StageLog>& logs);
// The rules of the fit's model (Model::PlausibilityWarnings; values in model.Parameters()
// order).
std::vector<std::string> ImplausibleUnitWarnings(const Model& model,
                                                 const std::vector<double>& values,
                                                 const std::vector<StageLog>& logs);

}  // namespace pzt::identify
