#pragma once
// The pipeline's plots of the deployed loop: step_response.png (reference, continuous design
// and deployed law, the applied voltage, an input-disturbance step), bode.png (L, S, T of the
// continuous design and the deployed law, and the sensor noise's way to the command) and
// nyquist.png, with deployed.csv (the deployed run over the plotted window).

#include <string>

#include "pipeline_gates.hpp"

namespace pzt::cli {

// A window that shows the settling: twice the arrival, within 5 ms .. the horizon.
double PlotWindow(const DeployedLoop& loop);
// Reads DIR/step_response.csv (the continuous replay); writes the files above into DIR.
void WriteLoopPlots(const std::string& dir, const DeployedLoop& loop, const std::string& scenario,
                    double window_s);

}  // namespace pzt::cli
