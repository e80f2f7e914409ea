#pragma once
// Logs generated from known parameters: the independent truth the tests, the benchmarks and
// datasets/generated use. The truth runs through StageLoop in open loop with the adaptive
// Dormand-Prince integrator at tight tolerances, not through the fit's lean RK4 path, so a
// fit that recovers the parameters checks the two against each other.

#include <cstdint>
#include <string>

#include "pzt/core/signals.hpp"
#include "pzt/core/stage.hpp"
#include "pzt/identify/stage_log.hpp"

namespace pzt::identify {

enum class Excitation { kTriangle, kRandomTriangles, kMultisine, kChirp };
Excitation ParseExcitation(const std::string& name);  // triangle|random-triangles|multisine|chirp
std::string ExcitationName(Excitation kind);

struct GenerateOptions {
  Excitation excitation = Excitation::kTriangle;
  double rate_Hz = 10000.0;     // sample rate [Hz]
  double duration_s = 1.0;      // log length [s]; samples = duration * rate + 1
  double max_voltage_V = 80.0;  // excitations stay within [0, max_voltage_V]
  double noise_m = 1e-8;        // standard deviation of the Gaussian output noise [m]
  double offset_m = 0.0;        // sensor zero added to the output [m]
  // Seeds the noise and, for random triangles and multisines, the amplitudes and phases.
  // std::normal_distribution is implementation-defined: logs repeat exactly with libstdc++.
  uint64_t seed = 1;
  void Validate() const;
};

// The continuous excitation voltage of the options (random draws from the seed).
SignalPtr MakeExcitation(const GenerateOptions& options);

// Samples the excitation, faded in from 0 V over 50 ms, simulates the stage from rest (h = 0)
// and adds noise.
StageLog GenerateLog(const StageParams& truth, const GenerateOptions& options);

}  // namespace pzt::identify
