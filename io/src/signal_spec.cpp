#include "pzt/io/signal_spec.hpp"

#include <array>
#include <map>
#include <memory>
#include <sstream>
#include <utility>
#include <vector>

#include "pzt/core/errors.hpp"
#include "pzt/io/parse.hpp"
#include "pzt/io/table.hpp"

namespace pzt {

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
