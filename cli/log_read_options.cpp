#include "log_read_options.hpp"

#include <cstdio>

namespace pzt::cli {

identify::GapOptions LogReadArgs::Gaps() const {
  identify::GapOptions gaps;
  gaps.handling = identify::ParseGapHandling(gap_handling);
  gaps.gap_factor = gap_factor;
  gaps.min_segment_samples = read.min_samples;
  gaps.Validate();
  return gaps;
}

void AddLogReadOptions(CLI::App* c, LogReadArgs* a, const std::string& group) {
  std::vector<CLI::Option*> added;
  added.push_back(
      c->add_option(
           "--gaps", a->gap_handling,
           "Time steps above --gap-factor times the median (lost rows, a paused\n"
           "recording): split (fit the segments between gaps as separate logs sharing the\n"
           "parameters, each after a gap with its own estimated initial state; segments\n"
           "shorter than 20 samples are left out), refuse (exit 2 naming the file and\n"
           "line), or ignore (integrate through, the input interpolated across the gap).\n"
           "Validation logs are never split: split notes their gaps. fit.json \"gaps\"\n"
           "says what was found and done")
          ->capture_default_str());
  added.push_back(
      c->add_option("--gap-factor", a->gap_factor,
                    "A time step above this many times the log's median step is a gap (5: up to\n"
                    "four consecutive dropped rows are integrated through)")
          ->capture_default_str());
  identify::LogReadOptions& r = a->read;
  added.push_back(c->add_option("--time-col", r.time_column,
                                "Time column, header name or 1-based index (default: t_s, time, "
                                "...)"));
  added.push_back(c->add_option("--input-col", r.input_column,
                                "Voltage column (default: voltage_V, u_V, u, input, ...)"));
  added.push_back(
      c->add_option("--output-col", r.output_column,
                    "Displacement column (default: displacement_m, x_m, y, position, ...)"));
  added.push_back(
      c->add_option("--rate", r.rate_Hz, "Sample rate [Hz] of logs without a time column"));
  added.push_back(
      c->add_option("--time-unit", r.time_unit, "s, ms or us (default: header suffix, else s)"));
  added.push_back(c->add_option(
      "--input-unit", r.input_unit,
      "V, mV or kV (a voltage: piezo-stage) or N, mN or kN (a force:\n"
      "bouc-wen-oscillator); default: the header suffix (u_V, u_N), else the model's;\n"
      "a log of the other quantity than the model's input is refused"));
  added.push_back(c->add_option("--output-unit", r.output_unit,
                                "m, mm, um or nm (default: header suffix, else m)"));
  if (!group.empty())  // "" would hide them
    for (CLI::Option* o : added) o->group(group);
}

namespace {
std::string Number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
}  // namespace

std::vector<std::string> LogReadArguments(const LogReadArgs& a) {
  std::vector<std::string> out;
  const auto add = [&](const char* flag, const std::string& value) {
    if (!value.empty()) out.insert(out.end(), {flag, value});
  };
  const identify::LogReadOptions& r = a.read;
  add("--time-col", r.time_column);
  add("--input-col", r.input_column);
  add("--output-col", r.output_column);
  add("--input-unit", r.input_unit);
  add("--output-unit", r.output_unit);
  add("--time-unit", r.time_unit);
  if (r.rate_Hz > 0) add("--rate", Number(r.rate_Hz));
  const LogReadArgs defaults;
  if (a.gap_handling != defaults.gap_handling) add("--gaps", a.gap_handling);
  if (a.gap_factor != defaults.gap_factor) add("--gap-factor", Number(a.gap_factor));
  return out;
}

}  // namespace pzt::cli
