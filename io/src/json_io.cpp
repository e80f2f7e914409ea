#include "pzt/io/json_io.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

#include "pzt/core/errors.hpp"
#include "pzt/core/named_values.hpp"
#include "pzt/io/parse.hpp"
#include "pzt/io/table.hpp"

namespace pzt {

using nlohmann::json;

nlohmann::json StageToJson(const StageParams& p) {
  if (p.play) return PlayStageToJson(p);
  return {{"m", p.m_kg},      {"b", p.b_Ns_per_m},    {"k", p.k_N_per_m},       {"d", p.d_m_per_V},
          {"alpha", p.alpha}, {"beta", p.beta_per_V}, {"gamma", p.gamma_per_V}, {"n", p.n}};
}

std::string JsonForMessage(const json& value) {
  return Printable(value.dump(-1, ' ', false, json::error_handler_t::replace));
}

double RequireNumber(const json& j, const std::string& key, const std::string& file) {
  if (!j.contains(key)) throw InputError(file, 0, key, "missing");
  const json& v = j.at(key);
  if (!v.is_number())
    throw InputError(file, 0, key, "expected a number, found " + JsonForMessage(v));
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw InputError(file, 0, key, "not finite");
  return x;
}

StageParams StageFromJson(const json& j_in, const std::string& file) {
  if (!j_in.is_object())
    throw InputError(file, 0, "", "expected a JSON object of stage parameters");
  const json& j = j_in.contains("parameters") ? j_in.at("parameters") : j_in;
  if (!j.is_object()) throw InputError(file, 0, "parameters", "expected an object");
  if (j_in.contains("model") && j_in.at("model") == "pi") return PlayStageFromJson(j_in, file);
  if (j_in.contains("model") && j_in.at("model") != "piezo-stage")
    throw InputError(file, 0, "model",
                     "is " + JsonForMessage(j_in.at("model")) +
                         "; only \"piezo-stage\" and \"pi\" drive this loop");
  StageParams p;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const auto& names = StageParameterNames();
    if (std::find(names.begin(), names.end(), it.key()) == names.end())
      throw InputError(file, 0, (j_in.contains("parameters") ? "parameters." : "") + it.key(),
                       "unknown stage parameter; valid: " + JoinNames(names));
    SetStageParameter(p, it.key(), RequireNumber(j, it.key(), file));
  }
  try {
    Validate(p);
  } catch (const InvalidArgument& e) {
    throw InputError(file, 0, "", e.what());
  }
  return p;
}

nlohmann::json GainsToJson(const PidGains& g) { return {{"Kp", g.kp}, {"Ki", g.ki}, {"Kd", g.kd}}; }

PidGains GainsFromJson(const json& j, const std::string& file) {
  if (!j.is_object()) throw InputError(file, 0, "", "expected a JSON object with Kp, Ki, Kd");
  PidGains g;
  g.kp = RequireNumber(j, "Kp", file);
  g.ki = RequireNumber(j, "Ki", file);
  g.kd = RequireNumber(j, "Kd", file);
  return g;
}

nlohmann::json IndicesToJson(const Indices& i, const CompositeWeights& w) {
  json out = json::object();
  for (const IndexSpec& spec : kIndexSpecs) out[std::string(spec.name)] = i.Get(spec.kind, w);
  return out;
}

nlohmann::json StepInfoToJson(const StepInfo& s) {
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"rise_time_ms", num(s.rise_time_s * 1e3)},
          {"rise_time_0_90_ms", num(s.rise_time_0_90_s * 1e3)},
          {"settling_time_ms", num(s.settling_time_s * 1e3)},
          {"settling_min", num(s.settling_min)},
          {"settling_max", num(s.settling_max)},
          {"overshoot_pct", num(s.overshoot_pct)},
          {"undershoot_pct", num(s.undershoot_pct)},
          {"peak", num(s.peak)},
          {"peak_time_ms", num(s.peak_time_s * 1e3)},
          {"final_value", num(s.y_final)}};
}

nlohmann::json ControllerToJson(const ControllerOptions& c) {
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"mode", LoopModeName(c.mode)},
          {"derivative_on", DerivativeOnName(c.derivative_on)},
          {"derivative_filter_s", c.derivative_filter_s},
          {"u_min_V", num(c.u_min_V)},
          {"u_max_V", num(c.u_max_V)},
          {"anti_windup", AntiWindupName(c.anti_windup)},
          {"tracking_time_s", c.tracking_time_s},
          {"slew_rate_V_per_s", num(c.slew_rate_V_per_s)},
          {"observer_drive", ObserverDriveName(c.observer_drive)},
          {"observer_poles_rad_per_s", c.observer_poles_rad_per_s}};
}

ControllerOptions ControllerFromJson(const json& j, const std::string& file,
                                     const std::string& where) {
  if (!j.is_object()) throw InputError(file, 0, where, "expected an object of controller options");
  ControllerOptions c;
  const double inf = std::numeric_limits<double>::infinity();
  auto number_or = [&](const std::string& key, double if_null) {
    if (j.at(key).is_null()) return if_null;
    return RequireNumber(j, key, file);
  };
  auto text = [&](const std::string& key) {
    if (!j.at(key).is_string()) throw InputError(file, 0, where + "." + key, "expected a string");
    return j.at(key).get<std::string>();
  };
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    try {
      if (key == "mode") {
        c.mode = ParseLoopMode(text(key));
      } else if (key == "derivative_on") {
        c.derivative_on = ParseDerivativeOn(text(key));
      } else if (key == "derivative_filter_s") {
        c.derivative_filter_s = number_or(key, 0.0);
      } else if (key == "u_min_V") {
        c.u_min_V = number_or(key, -inf);
      } else if (key == "u_max_V") {
        c.u_max_V = number_or(key, inf);
      } else if (key == "anti_windup") {
        c.anti_windup = ParseAntiWindup(text(key));
      } else if (key == "tracking_time_s") {
        c.tracking_time_s = number_or(key, 0.0);
      } else if (key == "slew_rate_V_per_s") {
        c.slew_rate_V_per_s = number_or(key, inf);
      } else if (key == "observer_drive") {
        c.observer_drive = ParseObserverDrive(text(key));
      } else if (key == "observer_poles_rad_per_s") {
        const json& poles = it.value();
        if (!poles.is_array() || poles.size() != 3)
          throw InvalidArgument("expected three poles [rad/s]");
        for (int i = 0; i < 3; ++i) {
          if (!poles[i].is_number()) throw InvalidArgument("expected three numbers");
          c.observer_poles_rad_per_s[i] = poles[i].get<double>();
        }
      } else {
        throw InvalidArgument(
            "unknown controller option; valid: mode, derivative_on, derivative_filter_s, "
            "u_min_V, u_max_V, anti_windup, tracking_time_s, slew_rate_V_per_s, observer_drive, "
            "observer_poles_rad_per_s");
      }
    } catch (const InvalidArgument& e) {
      throw InputError(file, 0, where + "." + key, e.what());
    }
  }
  try {
    c.Validate();
  } catch (const InvalidArgument& e) {
    throw InputError(file, 0, where, e.what());
  }
  return c;
}

nlohmann::json RingingToJson(const Ringing& g) {
  return {{"from_s", g.from_s},
          {"total_variation_V", g.total_variation_V},
          {"du_rms_V_per_s", g.du_rms_V_per_s},
          {"peak_to_peak_V", g.peak_to_peak_V},
          {"frequency_Hz", g.frequency_Hz}};
}

nlohmann::json IntegrationToJson(const IntegrationStats& s) {
  return {{"status", IntegrationStatusName(s.status)},
          {"method", IntegratorMethodName(s.method)},
          {"t_end_s", s.t_end_s},
          {"steps", s.steps},
          {"rejected_steps", s.rejected_steps},
          {"derivative_evaluations", s.derivative_evaluations},
          {"reversals", s.reversals},
          {"reversals_inside_shortest_steps", s.reversals_inside_shortest_steps}};
}

namespace {

// Replays a document that failed to parse, keeping track of the key path, so that the error
// names the field ("gains.Kp: number overflow") and not only a byte offset.
class ErrorLocator : public nlohmann::json_sax<json> {
 public:
  bool null() override { return Value(); }
  bool boolean(bool) override { return Value(); }
  bool number_integer(number_integer_t) override { return Value(); }
  bool number_unsigned(number_unsigned_t) override { return Value(); }
  bool number_float(number_float_t, const string_t&) override { return Value(); }
  bool string(string_t&) override { return Value(); }
  bool binary(binary_t&) override { return Value(); }
  bool start_object(std::size_t) override { return Open(false); }
  bool key(string_t& k) override {
    levels_.back().key = k;
    return true;
  }
  bool end_object() override { return Close(); }
  bool start_array(std::size_t) override { return Open(true); }
  bool end_array() override { return Close(); }
  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::detail::exception& e) override {
    position_ = position;
    failed_in_value_ = e.id == 406 || e.id == 101;  // number overflow, syntax error in a value
    if (e.id == 406) {
      reason_ = "'" + last_token + "' is beyond the range of a double (about +-1.8e308)";
    } else {
      // nlohmann's explanation without "[json.exception...] parse error at line 1, column 2: ".
      reason_ = e.what();
      const size_t colon = reason_.find(": ");
      if (colon != std::string::npos) reason_ = reason_.substr(colon + 2);
    }
    return false;
  }

  // "parameters.m", "limits[1]"; "" at the top level.
  std::string Path() const {
    std::string path;
    for (size_t i = 0; i < levels_.size(); ++i) {
      const Level& l = levels_[i];
      if (l.array) {
        const long index = l.index + (i + 1 == levels_.size() && failed_in_value_ ? 1 : 0);
        if (index >= 0) path += "[" + std::to_string(index) + "]";
      } else if (!l.key.empty()) {
        path += (path.empty() ? "" : ".") + l.key;
      }
    }
    return path;
  }
  std::size_t position() const { return position_; }
  const std::string& reason() const { return reason_; }

 private:
  struct Level {
    bool array = false;
    long index = -1;  // of the last value read in an array
    std::string key;  // of the value being read in an object
  };
  bool Value() {
    if (!levels_.empty() && levels_.back().array) ++levels_.back().index;
    return true;
  }
  bool Open(bool array) {
    Value();
    levels_.push_back({array, -1, ""});
    return true;
  }
  bool Close() {
    levels_.pop_back();
    return true;
  }
  std::vector<Level> levels_;
  std::size_t position_ = 0;
  bool failed_in_value_ = false;
  std::string reason_;
};

}  // namespace

json ReadJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "cannot open the file for reading");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  if (const std::string problem = NotTextProblem(text.substr(0, 4096)); !problem.empty())
    throw InputError(path, 0, "", problem);
  try {
    return json::parse(text);
  } catch (const json::exception&) {
    // Parse again to find where and in which field; number overflow (1e400) is an
    // out_of_range, not a parse_error, so both are caught.
    ErrorLocator locator;
    json::sax_parse(text, &locator);
    int line = 1, column = 1;
    for (size_t i = 0; i + 1 < locator.position() && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    throw InputError(path, line, Printable(locator.Path()),
                     "invalid JSON at column " + std::to_string(column) + ": " +
                         Printable(locator.reason(), 200));
  }
}

void WriteJsonFile(const std::string& path, const json& j) {
  WriteFileAtomically(path, j.dump(2) + "\n");
}

}  // namespace pzt
