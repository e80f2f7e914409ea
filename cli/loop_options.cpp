#include "loop_options.hpp"

#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>

#include "option_group.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/parse.hpp"
#include "pzt/tune/gains_file.hpp"

namespace pzt::cli {

void AddLoopOptions(CLI::App* c, LoopArgs* a) {
  const OptionGroup plant(c, "Plant"), controller(c, "Controller"), integrator(c, "Integrator");
  plant.Plain("--plant", a->plant_file,
              "Stage parameters: JSON {\"m\",\"b\",\"k\",\"d\",\"alpha\",\"beta\",\"gamma\"} "
              "or a fit.json of 'pzt identify': the Bouc-Wen stage or the Prandtl-Ishlinskii "
              "one (--model pi), docs/model.md (default: thesis table 4.1)");
  plant.Plain("--model", a->model_file,
              "Parameters the observer and feedforward assume (default: the plant's); a pi "
              "fit.json feeds forward its inverse operator instead of the observer");
  controller.Add("--mode", a->mode, "Loop: " + JoinNames(kLoopModeNames, ", ", " or "));
  controller.Plain("--gains", a->gains_file,
                   "Gains JSON with Kp, Ki, Kd; a gains.json of 'pzt tune' also gives the "
                   "controller it was tuned with (limits, anti-windup, derivative, observer), "
                   "which the options here replace one by one");
  controller.Add("--kp", a->kp, "Proportional gain [V/V] on e = u_ref - x/d");
  controller.Add("--ki", a->ki, "Integral gain [1/s]");
  controller.Add("--kd", a->kd, "Derivative gain [s]");
  controller.Add("--derivative-on", a->derivative_on,
                 "Derivative of the error or of the measurement");
  controller.Add("--derivative-filter", a->derivative_filter_s,
                 "Derivative filter time constant Tf [s]; 0 = ideal derivative");
  controller.Plain("--u-limit", a->u_limit, "Amplifier output limits LO:HI [V], e.g. -30:150");
  controller.Add("--anti-windup", a->anti_windup, JoinNames(kAntiWindupNames, ", ", " or "));
  controller.Add("--slew-rate", a->slew_rate_V_per_s, "Amplifier slew-rate limit [V/s]; 0 = none");
  controller.Add("--observer-drive", a->observer_drive,
                 "Observer input: reference (thesis) or applied (the amplifier output)");
  controller.Add("--observer-poles", a->observer_poles,
                 "Observer poles [rad/s], three, comma-separated");
  integrator.Add(
      "--integrator", a->integrator,
      "expcol (default: adaptive exponential collocation, exact on the loop's linear part, "
      "--tolerance; runs dp45 instead for limits, slew, an observer on the applied voltage, a "
      "reference that is not made of steps, or a uniform output grid), dp45 "
      "(adaptive Dormand-Prince, --tolerance), ros34 (adaptive Rosenbrock-W, "
      "linearly implicit, --tolerance) or rk4 (fixed --step)");
  integrator.Add("--tolerance", a->tolerance,
                 "Relative and absolute tolerance of expcol, dp45 and ros34");
  integrator.Add("--step", a->step_s, "Step of rk4 [s]");
}

std::pair<double, double> ParseRange(const std::string& text, const std::string& what) {
  const size_t colon = text.find(':');
  if (colon == std::string::npos)
    throw InvalidArgument(what + " '" + text + "': expected LO:HI, e.g. -30:150");
  auto parse = [&](const std::string& s, double fallback) {
    if (s.empty()) return fallback;
    return ToDouble(s, what + " '" + Printable(text) + "'");
  };
  const double inf = std::numeric_limits<double>::infinity();
  const double lo = parse(text.substr(0, colon), -inf);
  const double hi = parse(text.substr(colon + 1), inf);
  if (!(lo < hi)) throw InvalidArgument(what + " '" + text + "': needs LO < HI");
  return {lo, hi};
}

namespace {
std::array<double, 3> ParsePoles(const std::string& text) {
  std::array<double, 3> poles{};
  std::stringstream in(text);
  std::string item;
  int count = 0;
  while (std::getline(in, item, ',')) {
    const double v = ToDouble(item, "--observer-poles");
    if (count < 3) poles[count] = v;
    ++count;
  }
  if (count != 3)
    throw InvalidArgument("--observer-poles: expected three poles, got " + std::to_string(count));
  return poles;
}
}  // namespace

// A plant file may give only the parameters that differ from the thesis stage; say which were
// not given, so that a truncated or misspelt file does not pass for a complete one (n = 1 is
// the model's usual exponent, not a thesis figure, and is not listed).
StageParams ReadStageFile(const std::string& file) {
  const nlohmann::json j = ReadJsonFile(file);
  const StageParams p = StageFromJson(j, file);
  if (p.play) return p;  // a PI stage: every value given (PlayStageFromJson)
  const nlohmann::json& given = j.contains("parameters") ? j.at("parameters") : j;
  std::ostringstream defaulted;
  for (const std::string& name : StageParameterNames())
    if (name != "n" && !given.contains(name))
      defaulted << (defaulted.tellp() > 0 ? ", " : "") << name << " = "
                << GetStageParameter(p, name);
  if (defaulted.tellp() > 0)
    std::cerr << "pzt: warning: " << file << " does not give " << defaulted.str()
              << " (the thesis values, used)\n";
  return p;
}

LoopSpec<double> BuildLoopSpec(const LoopArgs& a, CLI::App* command) {
  LoopSpec<double> spec;
  if (!a.plant_file.empty()) spec.plant = ReadStageFile(a.plant_file);
  spec.model = a.model_file.empty() ? spec.plant : ReadStageFile(a.model_file);
  auto& c = spec.controller;
  // A gains file of `pzt tune` carries the controller the gains were tuned with (limits,
  // anti-windup, derivative, observer): its options stand unless given on the command line.
  bool from_file = false;
  if (!a.gains_file.empty()) {
    const bool explicit_gain =
        command->count("--kp") || command->count("--ki") || command->count("--kd");
    if (explicit_gain) throw InvalidArgument("give either --gains or --kp/--ki/--kd, not both");
    const GainsFile g = ReadGainsFile(a.gains_file);
    spec.gains = g.gains;
    from_file = g.missing.empty();
    if (from_file) c = g.controller;
    if (g.has_plant && a.plant_file.empty() && StageToJson(g.plant) != StageToJson(spec.plant))
      std::cerr << "pzt: warning: " << a.gains_file
                << " was tuned on another plant than the thesis stage simulated here; pass "
                   "--plant (e.g. the fit.json it was tuned on)\n";
  } else {
    spec.gains = {a.kp, a.ki, a.kd};
  }
  auto given = [&](const char* name) { return !from_file || command->count(name) > 0; };
  if (given("--mode")) c.mode = ParseLoopMode(a.mode);
  if (given("--derivative-on")) c.derivative_on = ParseDerivativeOn(a.derivative_on);
  if (given("--derivative-filter")) c.derivative_filter_s = a.derivative_filter_s;
  if (!a.u_limit.empty()) std::tie(c.u_min_V, c.u_max_V) = ParseRange(a.u_limit, "--u-limit");
  if (given("--anti-windup")) c.anti_windup = ParseAntiWindup(a.anti_windup);
  if (a.slew_rate_V_per_s < 0) ThrowViolation("--slew-rate", a.slew_rate_V_per_s, ">= 0");
  if (given("--slew-rate"))
    c.slew_rate_V_per_s =
        a.slew_rate_V_per_s > 0 ? a.slew_rate_V_per_s : ControllerOptions{}.slew_rate_V_per_s;
  if (given("--observer-drive")) c.observer_drive = ParseObserverDrive(a.observer_drive);
  if (given("--observer-poles")) c.observer_poles_rad_per_s = ParsePoles(a.observer_poles);
  return spec;
}

IntegratorOptions BuildIntegrator(const LoopArgs& a) {
  IntegratorOptions o;
  o.method = ParseIntegratorMethod(a.integrator);
  o.relative_tolerance = o.absolute_tolerance = a.tolerance;
  o.fixed_step_s = a.step_s;
  o.Validate();
  return o;
}

}  // namespace pzt::cli
