// How every option of pzt reads its value (docs/usage.md#options), installed once on the whole
// CLI11 app after the commands register, so no command can read a number differently:
// - a number is the whole text, decimal: no hex (0x10), no octal (010 is ten), no NaN or
//   infinity, no 1e400; an integer has no exponent or fraction (--budget 1e20 is refused, not
//   INT64_MAX), an unsigned one no sign (--seed -1 is refused, not 2^64 - 1), and it must fit
//   (99999999999999999999 is refused); an empty value is refused, not 0; a negative zero is
//   refused (--sample-interval -0);
// - options that contradict each other are refused before the command runs;
// - a range error a command raises with an internal name (SimulationOptions::t_end_s) names the
//   option the user gave instead.

#include "option_checks.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "pzt/core/errors.hpp"
#include "pzt/io/parse.hpp"

namespace pzt::cli {

namespace {

std::string Quote(const std::string& text) { return "'" + Printable(text) + "'"; }

// The checks of one number; may rewrite text to its canonical decimal form (CLI11 itself reads
// integers with base 0, as hex or octal).
std::string CheckFloat(std::string& text) {
  if (text.find_first_of("xXpP") != std::string::npos)
    return Quote(text) + " is not a decimal number";
  double v = 0.0;
  if (std::string problem = ParseDouble(text, &v); !problem.empty()) return problem;
  if (v == 0.0 && std::signbit(v)) return Quote(text) + " is a negative zero; write 0";
  return "";
}

std::string CheckInteger(std::string& text) {
  long long v = 0;
  if (std::string problem = ParseInteger(text, &v); !problem.empty()) return problem;
  text = std::to_string(v);
  return "";
}

std::string CheckUnsigned(std::string& text) {
  if (!text.empty() && text[0] == '-')
    return Quote(text) + " is negative; this option takes a whole number >= 0";
  std::uint64_t v = 0;
  if (std::string problem = ParseUnsigned(text, &v); !problem.empty()) return problem;
  text = std::to_string(v);
  return "";
}

void InstallNumberChecks(CLI::App* app) {
  const CLI::Validator float_check(CheckFloat, "", "decimal number");
  const CLI::Validator integer_check(CheckInteger, "", "decimal integer");
  const CLI::Validator unsigned_check(CheckUnsigned, "", "decimal integer >= 0");
  for (CLI::Option* option : app->get_options()) {
    const std::string type = option->get_type_name();
    // transform, not check: CLI11 marks a check non-modifying, and the canonical decimal text
    // must reach its conversion (which reads base 0: 010 as octal 8, 0x10 as hex).
    if (type.rfind("FLOAT", 0) == 0) option->transform(float_check);
    if (type.rfind("INT", 0) == 0) option->transform(integer_check);
    if (type.rfind("UINT", 0) == 0) option->transform(unsigned_check);
  }
  for (CLI::App* sub : app->get_subcommands({})) InstallNumberChecks(sub);
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// Column options that cannot name the same column (by index or header name).
constexpr const char* kColumnOptions[] = {"--time-col", "--input-col", "--output-col"};

// Options that are a period or horizon: > 0 whether or not the option they serve is given.
constexpr const char* kPositiveOptions[] = {"--ts", "--t-end"};

// An internal name in a range error, and the option that sets it.
struct FieldFlag {
  const char* field;
  const char* flag;
};
constexpr FieldFlag kFieldFlags[] = {
    {"SimulationOptions::t_end_s", "--t-end"},
    {"SimulationOptions::output.interval_s", "--sample-interval"},
    {"ExportSettings::t_end_s", "--t-end"},
    {"Scenario::t_end_s", "--t-end"},
    {"IntegratorOptions::relative_tolerance", "--tolerance"},
    {"IntegratorOptions::fixed_step_s", "--step"},
    {"ControllerOptions::derivative_filter_s", "--derivative-filter"},
    {"ControllerOptions::slew_rate_V_per_s", "--slew-rate"},
    {"CompositeWeights::iae", "--iae-weight"},
    {"CompositeWeights::itse", "--itse-weight"},
    {"StepInfoOptions::rise_low", "--rise-low"},
    {"StepInfoOptions::settling_band", "--settling-band"},
    {"IdentifyOptions::max_iterations", "--max-iterations"},
    {"IdentifyOptions::multistart", "--multistart"},
    {"IdentifyOptions::screening_starts", "--screening-starts"},
    {"IdentifyOptions::threads", "--threads"},
    {"IdentifyOptions::loss_scale_m", "--loss-scale"},
    {"IdentifyOptions::delay_search_samples", "--delay-search"},
    {"IdentifyOptions::sensor_noise_m", "--sensor-noise"},
    {"IdentifyOptions::sensor_noise_bandwidth_Hz", "--sensor-noise"},
    {"LogReadOptions::rate_Hz", "--rate"},
    {"DiscretizationOptions::sample_time_s", "--ts"},
    {"SampledObjectiveOptions::sample_time_s", "--ts"},
    {"SampledObjectiveOptions::max_du_rms_V_per_s", "--max-du-rms"},
    {"SampledObjectiveOptions::ringing_penalty", "--ringing-penalty"},
    {"SensorOptions::noise_rms_m", "--sensor-noise"},
    {"SensorOptions::quantum_m", "--sensor-quantum"},
    {"TuneOptions::max_evaluations", "--budget"},
    {"TuneOptions::threads", "--threads"},
    {"TuneOptions::time_limit_s", "--time-limit"},
    {"SweepOptions::budget_evaluations", "--budget"},
    {"SweepOptions::jobs", "--jobs"},
    {"SweepOptions::seeds", "--seeds"},
    {"SweepOptions::threads", "--threads"},
    {"ThesisFlowOptions::comparison_budget", "--budget"},
    {"ThesisFlowOptions::threads", "--threads"},
};

const CLI::Option* Given(const CLI::App* command, const char* flag) {
  const CLI::Option* option = command->get_option_no_throw(flag);
  return option && option->count() > 0 && !option->results().empty() ? option : nullptr;
}

}  // namespace

void InstallOptionChecks(CLI::App* app) { InstallNumberChecks(app); }

void CheckContradictions(const CLI::App* command) {
  for (size_t i = 0; i < std::size(kColumnOptions); ++i)
    for (size_t j = i + 1; j < std::size(kColumnOptions); ++j) {
      const CLI::Option* a = Given(command, kColumnOptions[i]);
      const CLI::Option* b = Given(command, kColumnOptions[j]);
      if (a && b && Lower(a->results().back()) == Lower(b->results().back()))
        throw InvalidArgument(a->get_name() + " and " + b->get_name() + " both name column " +
                              Quote(a->results().back()) +
                              "; each must be a different column of the log");
    }
  for (const char* flag : kPositiveOptions)
    if (const CLI::Option* option = Given(command, flag)) {
      double v = 0.0;
      if (ParseDouble(option->results().back(), &v).empty() && !(v > 0))
        throw InvalidArgument(option->get_name() + " " + Quote(option->results().back()) +
                              ": must be > 0");
    }
}

std::string NameOptionsIn(const CLI::App* command, const std::string& message) {
  for (const FieldFlag& f : kFieldFlags) {
    const std::string field = f.field;
    if (message.rfind(field + " ", 0) != 0 || !Given(command, f.flag)) continue;
    return f.flag + message.substr(field.size());
  }
  return message;
}

}  // namespace pzt::cli
