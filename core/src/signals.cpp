#include "pzt/core/signals.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/core/parse.hpp"
#include "pzt/core/table.hpp"

namespace pzt {

namespace {
constexpr double kPi = 3.14159265358979323846;

void RequireFinite(const std::string& where, double v) {
  if (!std::isfinite(v)) ThrowViolation(where, v, "finite");
}
void RequirePositive(const std::string& where, double v) {
  RequireFinite(where, v);
  if (!(v > 0)) ThrowViolation(where, v, "> 0");
}
}  // namespace

// ---- step
StepSignal::StepSignal(double final_V, double time_s, double initial_V)
    : final_V_(final_V), time_s_(time_s), initial_V_(initial_V) {
  RequireFinite("step amplitude", final_V);
  RequireFinite("step initial", initial_V);
  RequireFinite("step time", time_s);
  if (time_s < 0) ThrowViolation("step time", time_s, ">= 0");
}

SignalSample StepSignal::At(double t, Side side) const {
  if (t > time_s_ || (t == time_s_ && (side == Side::kRight || time_s_ == 0.0)))
    return {final_V_, 0.0};
  return {initial_V_, 0.0};
}

double StepSignal::NextBreakpoint(double t) const {
  return (time_s_ > 0 && t < time_s_) ? time_s_ : kNoBreakpoint;
}

nlohmann::json StepSignal::ToJson() const {
  return {
      {"kind", "step"}, {"amplitude_V", final_V_}, {"time_s", time_s_}, {"initial_V", initial_V_}};
}

// ---- triangle
TriangleSignal::TriangleSignal(double amplitude_V, double frequency_Hz, double offset_V)
    : amplitude_V_(amplitude_V), frequency_Hz_(frequency_Hz), offset_V_(offset_V) {
  RequireFinite("triangle amplitude", amplitude_V);
  RequirePositive("triangle frequency", frequency_Hz);
  RequireFinite("triangle offset", offset_V);
}

SignalSample TriangleSignal::At(double t, Side side) const {
  // Phase in half periods; the signal rises on even halves and falls on odd ones.
  const double half = 2.0 * frequency_Hz_ * std::max(t, 0.0);
  double k = std::floor(half);
  double frac = half - k;
  if (frac == 0.0 && side == Side::kLeft && half > 0) {
    k -= 1.0;
    frac = 1.0;
  }
  const bool rising = std::fmod(k, 2.0) == 0.0;
  const double slope = 2.0 * frequency_Hz_ * amplitude_V_;
  const double value = rising ? frac : 1.0 - frac;
  return {offset_V_ + amplitude_V_ * value, rising ? slope : -slope};
}

double TriangleSignal::NextBreakpoint(double t) const {
  const double half_period = 0.5 / frequency_Hz_;
  const double k = std::floor(std::max(t, 0.0) / half_period);
  double next = (k + 1.0) * half_period;
  if (next <= t) next += half_period;
  return next;
}

nlohmann::json TriangleSignal::ToJson() const {
  return {{"kind", "triangle"},
          {"amplitude_V", amplitude_V_},
          {"frequency_Hz", frequency_Hz_},
          {"offset_V", offset_V_}};
}

// ---- multisine
MultisineSignal::MultisineSignal(std::vector<SineComponent> components, double offset_V)
    : components_(std::move(components)), offset_V_(offset_V) {
  if (components_.empty()) throw InvalidArgument("multisine: at least one component is needed");
  for (const auto& c : components_) {
    RequireFinite("sine amplitude", c.amplitude_V);
    RequirePositive("sine frequency", c.frequency_Hz);
    RequireFinite("sine phase", c.phase_rad);
  }
  RequireFinite("sine offset", offset_V);
}

SignalSample MultisineSignal::At(double t, Side) const {
  SignalSample s{offset_V_, 0.0};
  for (const auto& c : components_) {
    const double w = 2.0 * kPi * c.frequency_Hz;
    s.value += c.amplitude_V * std::sin(w * t + c.phase_rad);
    s.slope += c.amplitude_V * w * std::cos(w * t + c.phase_rad);
  }
  return s;
}

nlohmann::json MultisineSignal::ToJson() const {
  nlohmann::json comps = nlohmann::json::array();
  for (const auto& c : components_)
    comps.push_back({{"amplitude_V", c.amplitude_V},
                     {"frequency_Hz", c.frequency_Hz},
                     {"phase_rad", c.phase_rad}});
  return {{"kind", components_.size() == 1 ? "sine" : "multisine"},
          {"offset_V", offset_V_},
          {"components", comps}};
}

// ---- chirp
ChirpSignal::ChirpSignal(double amplitude_V, double f0_Hz, double f1_Hz, double duration_s,
                         double offset_V)
    : amplitude_V_(amplitude_V),
      f0_Hz_(f0_Hz),
      f1_Hz_(f1_Hz),
      duration_s_(duration_s),
      offset_V_(offset_V) {
  RequireFinite("chirp amplitude", amplitude_V);
  RequirePositive("chirp f0", f0_Hz);
  RequirePositive("chirp f1", f1_Hz);
  RequirePositive("chirp duration", duration_s);
  RequireFinite("chirp offset", offset_V);
}

SignalSample ChirpSignal::At(double t, Side side) const {
  const double tc = std::max(0.0, t);
  const double rate = (f1_Hz_ - f0_Hz_) / duration_s_;
  double phase, freq;
  if (tc < duration_s_ || (tc == duration_s_ && side == Side::kLeft)) {
    phase = 2.0 * kPi * (f0_Hz_ * tc + 0.5 * rate * tc * tc);
    freq = f0_Hz_ + rate * tc;
  } else {
    const double end_phase =
        2.0 * kPi * (f0_Hz_ * duration_s_ + 0.5 * rate * duration_s_ * duration_s_);
    phase = end_phase + 2.0 * kPi * f1_Hz_ * (tc - duration_s_);
    freq = f1_Hz_;
  }
  return {offset_V_ + amplitude_V_ * std::sin(phase),
          amplitude_V_ * 2.0 * kPi * freq * std::cos(phase)};
}

double ChirpSignal::NextBreakpoint(double t) const {
  return t < duration_s_ ? duration_s_ : kNoBreakpoint;
}

nlohmann::json ChirpSignal::ToJson() const {
  return {{"kind", "chirp"}, {"amplitude_V", amplitude_V_}, {"f0_Hz", f0_Hz_},
          {"f1_Hz", f1_Hz_}, {"duration_s", duration_s_},   {"offset_V", offset_V_}};
}

// ---- sampled
SampledSignal::SampledSignal(std::vector<double> t_s, std::vector<double> values,
                             std::string source)
    : t_s_(std::move(t_s)), values_(std::move(values)), source_(std::move(source)) {
  if (t_s_.size() != values_.size())
    throw InvalidArgument("sampled signal: " + std::to_string(t_s_.size()) + " times but " +
                          std::to_string(values_.size()) + " values");
  if (t_s_.size() < 2) throw InvalidArgument("sampled signal: at least two samples are needed");
  for (size_t i = 0; i < t_s_.size(); ++i) {
    RequireFinite("sampled signal time " + std::to_string(i), t_s_[i]);
    RequireFinite("sampled signal value " + std::to_string(i), values_[i]);
    if (i > 0 && !(t_s_[i] > t_s_[i - 1]))
      ThrowViolation("sampled signal time " + std::to_string(i), t_s_[i],
                     "strictly increasing (previous " + std::to_string(t_s_[i - 1]) + ")");
  }
}

SignalSample SampledSignal::At(double t, Side side) const {
  const size_t n = t_s_.size();
  if (t < t_s_.front() || (t == t_s_.front() && side == Side::kLeft)) return {values_.front(), 0.0};
  if (t > t_s_.back() || (t == t_s_.back() && side == Side::kRight)) return {values_.back(), 0.0};
  // Segment [i, i + 1] containing t; at a sample, the one on the requested side.
  size_t i;
  if (side == Side::kRight) {
    i = static_cast<size_t>(std::upper_bound(t_s_.begin(), t_s_.end(), t) - t_s_.begin()) - 1;
  } else {
    i = static_cast<size_t>(std::lower_bound(t_s_.begin(), t_s_.end(), t) - t_s_.begin()) - 1;
  }
  i = std::min(i, n - 2);
  const double slope = (values_[i + 1] - values_[i]) / (t_s_[i + 1] - t_s_[i]);
  return {values_[i] + slope * (t - t_s_[i]), slope};
}

double SampledSignal::NextBreakpoint(double t) const {
  auto it = std::upper_bound(t_s_.begin(), t_s_.end(), t);
  return it == t_s_.end() ? kNoBreakpoint : *it;
}

nlohmann::json SampledSignal::ToJson() const {
  return {{"kind", "sampled"},
          {"source", source_},
          {"samples", t_s_.size()},
          {"t_begin_s", t_s_.front()},
          {"t_end_s", t_s_.back()}};
}

// ---- specs
namespace {

struct SpecArgs {
  std::string kind;
  std::map<std::string, std::string> values;
  std::string spec;
  std::vector<std::string> keys;  // the keys the kind asked for, in order: the valid ones

  double Number(const std::string& key, double fallback, bool required = false) {
    keys.push_back(key);
    auto it = values.find(key);
    if (it == values.end()) {
      if (required) throw InvalidArgument("signal '" + spec + "': missing '" + key + "='");
      return fallback;
    }
    double v = 0.0;
    if (const std::string problem = ParseDouble(it->second, &v); !problem.empty())
      throw InvalidArgument("signal '" + Printable(spec) + "': " + key + ": " + problem);
    values.erase(it);
    return v;
  }
  // A ';'-separated list; `fallback` where the key is absent (none: required).
  std::vector<double> List(const std::string& key, const std::vector<double>* fallback = nullptr) {
    keys.push_back(key);
    auto it = values.find(key);
    if (it == values.end() && fallback) return *fallback;
    if (it == values.end()) throw InvalidArgument("signal '" + spec + "': missing '" + key + "='");
    std::vector<double> out;
    std::stringstream in(it->second);
    std::string item;
    while (std::getline(in, item, ';')) {
      double v = 0.0;
      if (const std::string problem = ParseDouble(item, &v); !problem.empty())
        throw InvalidArgument("signal '" + Printable(spec) + "': " + key + ": " + problem +
                              " (separate items with ';')");
      out.push_back(v);
    }
    values.erase(it);
    return out;
  }
  std::string Text(const std::string& key, const std::string& fallback) {
    keys.push_back(key);
    auto it = values.find(key);
    if (it == values.end()) return fallback;
    std::string v = it->second;
    values.erase(it);
    return v;
  }
  // The numbers of `keys` in order (each its default where absent), with no other key left.
  template <size_t N>
  std::array<double, N> Numbers(const std::pair<const char*, double> (&defaults)[N]) {
    std::array<double, N> out;
    for (size_t i = 0; i < N; ++i) out[i] = Number(defaults[i].first, defaults[i].second);
    RequireConsumed();
    return out;
  }

  void RequireConsumed() const {
    if (values.empty()) return;
    std::string valid;
    for (const std::string& key : keys) valid += (valid.empty() ? "" : ", ") + key;
    throw InvalidArgument("signal '" + spec + "': unknown key '" + values.begin()->first +
                          "' for " + kind + "; valid keys: " + valid);
  }
};

SpecArgs Tokenize(const std::string& spec) {
  SpecArgs args;
  args.spec = spec;
  const size_t colon = spec.find(':');
  args.kind = spec.substr(0, colon);
  if (colon == std::string::npos) return args;
  std::stringstream in(spec.substr(colon + 1));
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InvalidArgument("signal '" + spec + "': '" + item + "' is not key=value");
    args.values[item.substr(0, eq)] = item.substr(eq + 1);
  }
  return args;
}

SignalPtr MakeStep(SpecArgs& a) {
  const auto [amp, time, initial] =
      a.Numbers({{"amplitude", 80.0}, {"time", 0.0}, {"initial", 0.0}});
  return std::make_shared<StepSignal>(amp, time, initial);
}

SignalPtr MakeTriangle(SpecArgs& a) {
  const auto [amp, f, offset] =
      a.Numbers({{"amplitude", 80.0}, {"frequency", 1.0}, {"offset", 0.0}});
  return std::make_shared<TriangleSignal>(amp, f, offset);
}

SignalPtr MakeSine(SpecArgs& a) {
  const auto [amp, f, phase, offset] =
      a.Numbers({{"amplitude", 40.0}, {"frequency", 1.0}, {"phase", 0.0}, {"offset", 0.0}});
  return std::make_shared<MultisineSignal>(std::vector<SineComponent>{{amp, f, phase}}, offset);
}

SignalPtr MakeMultisine(SpecArgs& a) {
  const std::vector<double> amps = a.List("amplitudes");
  const std::vector<double> freqs = a.List("frequencies");
  const std::vector<double> zero_phases(amps.size(), 0.0);
  const std::vector<double> phases = a.List("phases", &zero_phases);
  const double offset = a.Number("offset", 0.0);
  a.RequireConsumed();
  if (freqs.size() != amps.size() || phases.size() != amps.size())
    throw InvalidArgument("signal '" + a.spec + "': amplitudes, frequencies and phases need " +
                          "the same number of items");
  std::vector<SineComponent> comps;
  for (size_t i = 0; i < amps.size(); ++i) comps.push_back({amps[i], freqs[i], phases[i]});
  return std::make_shared<MultisineSignal>(comps, offset);
}

SignalPtr MakeChirp(SpecArgs& a) {
  const auto [amp, f0, f1, duration, offset] = a.Numbers(
      {{"amplitude", 40.0}, {"f0", 0.5}, {"f1", 50.0}, {"duration", 1.0}, {"offset", 0.0}});
  return std::make_shared<ChirpSignal>(amp, f0, f1, duration, offset);
}

SignalPtr MakeSampled(SpecArgs& a) {
  const std::string file = a.Text("file", "");
  if (file.empty()) throw InvalidArgument("signal '" + a.spec + "': missing 'file='");
  const std::string time_col = a.Text("time", "1");
  const std::string value_col = a.Text("column", "2");
  a.RequireConsumed();
  const Table table = ReadTable(file);
  const int tc = FindColumn(table, time_col);
  const int vc = FindColumn(table, value_col);
  const std::vector<double> t = TimeColumn_s(table, tc);  // t_ms, t_us as identify reads them
  for (size_t i = 1; i < t.size(); ++i)
    if (!(t[i] > t[i - 1]))
      throw InputError(file, table.line_of_row[i], "time", "time does not increase");
  return std::make_shared<SampledSignal>(t, table.columns[vc], file);
}

// The signal kinds: name, help (keys with their defaults), and the factory reading the keys.
struct SignalKind {
  const char* name;
  const char* help;
  SignalPtr (*make)(SpecArgs&);
};
const SignalKind kSignalKinds[] = {
    {"step", "step:amplitude=80[,time=0,initial=0]", MakeStep},
    {"triangle", "triangle:amplitude=80[,frequency=1,offset=0]     0 -> A -> 0 once per period",
     MakeTriangle},
    {"sine", "sine:amplitude=40[,frequency=1,offset=0,phase=0]", MakeSine},
    {"multisine", "multisine:amplitudes=10;5,frequencies=1;7[,phases=0;0,offset=0]", MakeMultisine},
    {"chirp", "chirp:amplitude=40,f0=0.5,f1=50,duration=2[,offset=0]", MakeChirp},
    {"sampled",
     "sampled:file=log.csv[,time=1,column=2]          piecewise linear through a log\n"
     "                                                  (time in s; a t_ms or t_us header in "
     "ms, us)",
     MakeSampled},
};

}  // namespace

std::string SignalSpecHelp() {
  std::string help =
      "Signals are given as kind:key=value,...  (voltages in V, times in s, frequencies in Hz)";
  for (const SignalKind& kind : kSignalKinds) help += std::string("\n  ") + kind.help;
  return help;
}

SignalPtr ParseSignalSpec(const std::string& spec) {
  SpecArgs a = Tokenize(spec);
  for (const SignalKind& kind : kSignalKinds)
    if (a.kind == kind.name) return kind.make(a);
  std::string valid;
  for (const SignalKind& kind : kSignalKinds)
    valid += (valid.empty() ? "" : ", ") + std::string(kind.name);
  throw InvalidArgument("unknown signal kind '" + a.kind + "'; valid: " + valid + "\n" +
                        SignalSpecHelp());
}

}  // namespace pzt
