#pragma once
// Logs generated from known parameters: the independent truth the tests, the benchmarks and
// datasets/generated use. The truth runs through StageLoop in open loop with the adaptive
// Dormand-Prince integrator at tight tolerances, not through the fit's lean RK4 path, so a
// fit that recovers the parameters checks the two against each other.

#include <cstdint>
#include <string>

#include "pzt/core/named_values.hpp"
#include "pzt/core/signals.hpp"
#include "pzt/core/stage.hpp"
#include "pzt/identify/model.hpp"
#include "pzt/identify/stage_log.hpp"

namespace pzt::identify {

enum class Excitation { kTriangle, kRandomTriangles, kMultisine, kChirp };
inline constexpr NamedValue<Excitation> kExcitationNames[] = {
    {Excitation::kTriangle, "triangle"},
    {Excitation::kRandomTriangles, "random-triangles"},
    {Excitation::kMultisine, "multisine"},
    {Excitation::kChirp, "chirp"}};
Excitation ParseExcitation(const std::string& name);
std::string ExcitationName(Excitation kind);

// How the generated log begins (docs/identify.md, "Initial state"):
// rest: the excitation faded in from 0 V over 50 ms, so the first sample is at rest at 0 V;
// zero-history: the stage at rest at 0 V with h = 0 until the first sample, where the input
//   jumps to the excitation's value (at least 20 % of max_voltage_V): a DAC switched on at t0;
// window: a window cut from a longer run, the log starting window_lead_s after the faded-in
//   excitation began, mid-motion with hysteresis memory.
enum class GeneratedStart { kRest, kZeroHistory, kWindow };
inline constexpr NamedValue<GeneratedStart> kGeneratedStartNames[] = {
    {GeneratedStart::kRest, "rest"},
    {GeneratedStart::kZeroHistory, "zero-history"},
    {GeneratedStart::kWindow, "window"}};
GeneratedStart ParseGeneratedStart(const std::string& name);
std::string GeneratedStartName(GeneratedStart start);

struct GenerateOptions {
  Excitation excitation = Excitation::kTriangle;
  double rate_Hz = 10000.0;     // sample rate [Hz]
  double duration_s = 1.0;      // log length [s]; samples = duration * rate + 1
  double max_voltage_V = 80.0;  // excitations stay within [0, max_voltage_V]
  double noise_m = 1e-8;        // standard deviation of the Gaussian output noise [m]
  double offset_m = 0.0;        // sensor zero added to the output [m]
  GeneratedStart start = GeneratedStart::kRest;
  double window_lead_s = 0.25;  // of the run before a window's first sample [s]
  // The voltage the truth sees between samples: linear, or held at each sample (a DAC).
  InputHold hold = InputHold::kLinear;
  int delay_samples = 0;       // the sensor reports y(t_i) at t_{i + delay_samples}
  double drift_m_per_s = 0.0;  // a linear sensor drift added to the output [m/s]
  // Seeds the noise and, for random triangles and multisines, the amplitudes and phases.
  // std::normal_distribution is implementation-defined: logs repeat exactly with libstdc++.
  uint64_t seed = 1;
  // Seeds the noise alone when nonzero: the same excitation with a fresh noise draw.
  uint64_t noise_seed = 0;
  void Validate() const;
};

// The continuous excitation voltage of the options (random draws from the seed).
SignalPtr MakeExcitation(const GenerateOptions& options);

// Samples the excitation (started as options.start says), simulates the stage from rest at 0 V
// (h = 0) with the input held as options.hold says, and adds drift, delay and noise.
StageLog GenerateLog(const StageParams& truth, const GenerateOptions& options);

}  // namespace pzt::identify
