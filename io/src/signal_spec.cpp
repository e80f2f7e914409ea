#include "pzt/io/signal_spec.hpp"

#include <map>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/io/parse.hpp"
#include "pzt/io/table.hpp"

namespace pzt {

namespace {

struct SpecArgs {
  std::string kind;
  std::map<std::string, std::string> values;
  std::string spec;

  double Number(const std::string& key, double fallback, bool required = false) {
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
  std::vector<double> List(const std::string& key) {
    auto it = values.find(key);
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
    auto it = values.find(key);
    if (it == values.end()) return fallback;
    std::string v = it->second;
    values.erase(it);
    return v;
  }
  void RequireConsumed(const std::string& valid) {
    if (!values.empty())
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

}  // namespace

std::string SignalSpecHelp() {
  return "Signals are given as kind:key=value,...  (voltages in V, times in s, frequencies in Hz)\n"
         "  step:amplitude=80[,time=0,initial=0]\n"
         "  triangle:amplitude=80[,frequency=1,offset=0]     0 -> A -> 0 once per period\n"
         "  sine:amplitude=40[,frequency=1,offset=0,phase=0]\n"
         "  multisine:amplitudes=10;5,frequencies=1;7[,phases=0;0,offset=0]\n"
         "  chirp:amplitude=40,f0=0.5,f1=50,duration=2[,offset=0]\n"
         "  sampled:file=log.csv[,time=1,column=2]          piecewise linear through a log\n"
         "                                                  (time in s; a t_ms or t_us header in "
         "ms, us)";
}

SignalPtr ParseSignalSpec(const std::string& spec) {
  SpecArgs a = Tokenize(spec);
  SignalPtr out;
  if (a.kind == "step") {
    const double amp = a.Number("amplitude", 80.0);
    const double time = a.Number("time", 0.0);
    const double initial = a.Number("initial", 0.0);
    a.RequireConsumed("amplitude, time, initial");
    out = std::make_shared<StepSignal>(amp, time, initial);
  } else if (a.kind == "triangle") {
    const double amp = a.Number("amplitude", 80.0);
    const double f = a.Number("frequency", 1.0);
    const double offset = a.Number("offset", 0.0);
    a.RequireConsumed("amplitude, frequency, offset");
    out = std::make_shared<TriangleSignal>(amp, f, offset);
  } else if (a.kind == "sine") {
    SineComponent c;
    c.amplitude_V = a.Number("amplitude", 40.0);
    c.frequency_Hz = a.Number("frequency", 1.0);
    c.phase_rad = a.Number("phase", 0.0);
    const double offset = a.Number("offset", 0.0);
    a.RequireConsumed("amplitude, frequency, phase, offset");
    out = std::make_shared<MultisineSignal>(std::vector<SineComponent>{c}, offset);
  } else if (a.kind == "multisine") {
    const std::vector<double> amps = a.List("amplitudes");
    const std::vector<double> freqs = a.List("frequencies");
    std::vector<double> phases(amps.size(), 0.0);
    if (a.values.count("phases")) phases = a.List("phases");
    const double offset = a.Number("offset", 0.0);
    a.RequireConsumed("amplitudes, frequencies, phases, offset");
    if (freqs.size() != amps.size() || phases.size() != amps.size())
      throw InvalidArgument("signal '" + spec + "': amplitudes, frequencies and phases need " +
                            "the same number of items");
    std::vector<SineComponent> comps;
    for (size_t i = 0; i < amps.size(); ++i) comps.push_back({amps[i], freqs[i], phases[i]});
    out = std::make_shared<MultisineSignal>(comps, offset);
  } else if (a.kind == "chirp") {
    const double amp = a.Number("amplitude", 40.0);
    const double f0 = a.Number("f0", 0.5);
    const double f1 = a.Number("f1", 50.0);
    const double duration = a.Number("duration", 1.0);
    const double offset = a.Number("offset", 0.0);
    a.RequireConsumed("amplitude, f0, f1, duration, offset");
    out = std::make_shared<ChirpSignal>(amp, f0, f1, duration, offset);
  } else if (a.kind == "sampled") {
    const std::string file = a.Text("file", "");
    if (file.empty()) throw InvalidArgument("signal '" + spec + "': missing 'file='");
    const std::string time_col = a.Text("time", "1");
    const std::string value_col = a.Text("column", "2");
    a.RequireConsumed("file, time, column");
    const Table table = ReadTable(file);
    const int tc = FindColumn(table, time_col);
    const int vc = FindColumn(table, value_col);
    const std::vector<double> t = TimeColumn_s(table, tc);  // t_ms, t_us as identify reads them
    for (size_t i = 1; i < t.size(); ++i)
      if (!(t[i] > t[i - 1]))
        throw InputError(file, table.line_of_row[i], "time", "time does not increase");
    out = std::make_shared<SampledSignal>(t, table.columns[vc], file);
  } else {
    throw InvalidArgument("unknown signal kind '" + a.kind +
                          "'; valid: step, triangle, sine, multisine, chirp, sampled\n" +
                          SignalSpecHelp());
  }
  return out;
}

}  // namespace pzt
