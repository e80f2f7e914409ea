#include "pzt/identify/parameter_spec.hpp"

#include <algorithm>
#include <cstdlib>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/core/json_io.hpp"

namespace pzt::identify {

namespace {

constexpr const char* kIdentifiability =
    "with only voltage and displacement measured, the response depends on m, b and k only "
    "through m/k and b/k (the mechanics have unit DC gain), so a fit of all three has a flat "
    "direction. Fix one of them, e.g. --fix k=3e5; the fit then estimates m/k and b/k";

int PhysicalIndex(const std::string& name) {
  const auto& names = PhysicalNames();
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

int NuisanceIndex(const std::string& name) {
  const auto& names = NuisanceNames();
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

double ParseNumber(const std::string& text, const std::string& context) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v))
    throw InvalidArgument(context + ": '" + text + "' is not a finite number");
  return v;
}

}  // namespace

const std::array<std::string, kPhysicalCount>& PhysicalNames() {
  static const std::array<std::string, kPhysicalCount> names = {"m",     "b",    "k",    "d",
                                                                "alpha", "beta", "gamma"};
  return names;
}

const std::array<std::string, kNuisanceCount>& NuisanceNames() {
  static const std::array<std::string, kNuisanceCount> names = {"offset", "h0", "delay"};
  return names;
}

ParameterSpec::ParameterSpec() {
  physical[2].free = false;
  physical[2].value = StageParams{}.k_N_per_m;
  nuisance[2].free = false;
  nuisance[2].value = 0.0;
  nuisance[2].lower = 0.0;  // an output cannot lead its input
}

ParameterSetting& ParameterSpec::Setting(const std::string& name) {
  const int p = PhysicalIndex(name);
  if (p >= 0) return physical[p];
  const int q = NuisanceIndex(name);
  if (q >= 0) return nuisance[q];
  throw InvalidArgument("unknown parameter '" + name +
                        "'; valid: m, b, k, d, alpha, beta, gamma, offset, h0, delay");
}

const ParameterSetting& ParameterSpec::Setting(const std::string& name) const {
  return const_cast<ParameterSpec*>(this)->Setting(name);
}

void ParameterSpec::Free(const std::string& name) { Setting(name).free = true; }

void ParameterSpec::Fix(const std::string& name, double value) {
  if (name == "n") {
    n = value;
    return;
  }
  ParameterSetting& s = Setting(name);
  s.free = false;
  s.value = value;
}

void ParameterSpec::SetStart(const std::string& name, double value) { Setting(name).value = value; }

void ParameterSpec::SetBounds(const std::string& name, double lower, double upper) {
  ParameterSetting& s = Setting(name);
  s.lower = lower;
  s.upper = upper;
}

void ParameterSpec::Validate() const {
  if (physical[0].free && physical[1].free && physical[2].free)
    throw InvalidArgument("m, b and k are all free: " + std::string(kIdentifiability));
  if (!(n >= 1.0 && std::isfinite(n))) ThrowViolation("ParameterSpec::n", n, "n >= 1");
  bool any_free = false;
  auto check = [&](const std::string& name, const ParameterSetting& s, bool positive) {
    any_free = any_free || s.free;
    const std::string where = "ParameterSpec::" + name;
    if (!(s.lower < s.upper))
      ThrowViolation(where + ".lower", s.lower, "lower < upper (" + std::to_string(s.upper) + ")");
    if (positive && std::isfinite(s.lower) && s.lower < 0)
      ThrowViolation(where + ".lower", s.lower, "lower >= 0 (the parameter is positive)");
    if (!s.free && !s.HasValue())
      ThrowViolation(where + ".value", s.value, "a fixed parameter has a finite value");
    if (s.HasValue() && positive && !(s.value > 0))
      ThrowViolation(where + ".value", s.value, "> 0");
    if (s.HasValue() && (s.value < s.lower || s.value > s.upper))
      ThrowViolation(
          where + ".value", s.value,
          "within the bounds [" + std::to_string(s.lower) + ", " + std::to_string(s.upper) + "]");
  };
  for (int i = 0; i < kPhysicalCount; ++i)
    check(PhysicalNames()[i], physical[i], IsLogParameter(i));
  for (int i = 0; i < kNuisanceCount; ++i) check(NuisanceNames()[i], nuisance[i], false);
  if (nuisance[2].lower < 0)
    ThrowViolation("ParameterSpec::delay.lower", nuisance[2].lower,
                   "lower >= 0 (an output cannot lead its input)");
  if (!any_free) throw InvalidArgument("ParameterSpec: no parameter is free; nothing to fit");
}

std::string ParameterSpec::IdentifiabilityNote() const {
  std::ostringstream out;
  for (int i = 0; i < 3; ++i) {
    if (physical[i].free) continue;
    out << PhysicalNames()[i] << " is fixed at " << physical[i].value
        << (i == 0   ? " kg"
            : i == 1 ? " N s/m"
                     : " N/m")
        << ": from voltage and displacement only m/k and b/k are identifiable, so the other "
           "two of m, b, k are estimated relative to it.";
    break;
  }
  return out.str();
}

void ApplyAssignment(const std::string& text, const std::string& what, ParameterSpec* spec) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InvalidArgument(what + " '" + text +
                          "': expected name=" + (what == "--bounds" ? "lo:hi" : "value"));
  const std::string name = text.substr(0, eq), value = text.substr(eq + 1);
  const std::string context = what + " " + name;
  if (what == "--bounds") {
    const size_t colon = value.find(':');
    if (colon == std::string::npos)
      throw InvalidArgument(context + ": expected lo:hi, got '" + value + "'");
    const std::string lo = value.substr(0, colon), hi = value.substr(colon + 1);
    spec->SetBounds(name, lo.empty() ? -INFINITY : ParseNumber(lo, context),
                    hi.empty() ? INFINITY : ParseNumber(hi, context));
  } else if (what == "--start") {
    spec->SetStart(name, ParseNumber(value, context));
  } else {
    spec->Fix(name, ParseNumber(value, context));
  }
}

void ApplySpecJson(const nlohmann::json& j, const std::string& file, ParameterSpec* spec) {
  if (!j.is_object()) throw InputError(file, 0, "", "expected a JSON object");
  auto guarded = [&](const std::string& field, auto&& action) {
    try {
      action();
    } catch (const InvalidArgument& e) {
      throw InputError(file, 0, field, e.what());
    }
  };
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = it.key();
    const nlohmann::json& v = it.value();
    if (key == "free") {
      if (!v.is_array()) throw InputError(file, 0, key, "expected an array of names");
      for (const auto& name : v) {
        if (!name.is_string())
          throw InputError(file, 0, key, "expected names, found " + name.dump());
        guarded(key, [&] { spec->Free(name.get<std::string>()); });
      }
    } else if (key == "fix" || key == "start") {
      if (!v.is_object()) throw InputError(file, 0, key, "expected {name: value}");
      for (auto p = v.begin(); p != v.end(); ++p) {
        const double x = RequireNumber(v, p.key(), file);
        guarded(key + "." + p.key(),
                [&] { key == "fix" ? spec->Fix(p.key(), x) : spec->SetStart(p.key(), x); });
      }
    } else if (key == "bounds") {
      if (!v.is_object()) throw InputError(file, 0, key, "expected {name: [lo, hi]}");
      for (auto p = v.begin(); p != v.end(); ++p) {
        const auto& b = p.value();
        const std::string field = key + "." + p.key();
        if (!b.is_array() || b.size() != 2)
          throw InputError(file, 0, field, "expected [lo, hi] (null for no bound)");
        auto bound = [&](int i, double none) {
          if (b[i].is_null()) return none;
          if (!b[i].is_number()) throw InputError(file, 0, field, "bounds must be numbers or null");
          return b[i].get<double>();
        };
        const double lo = bound(0, -INFINITY), hi = bound(1, INFINITY);
        guarded(field, [&] { spec->SetBounds(p.key(), lo, hi); });
      }
    } else {
      throw InputError(file, 0, key, "unknown key; valid: free, fix, start, bounds");
    }
  }
}

StageParams StageFromPhysical(const std::array<double, kPhysicalCount>& v, double n) {
  StageParams p;
  for (int i = 0; i < kPhysicalCount; ++i) SetStageParameter(p, PhysicalNames()[i], v[i]);
  p.n = n;
  return p;
}

std::array<double, kPhysicalCount> PhysicalFromStage(const StageParams& p) {
  std::array<double, kPhysicalCount> v;
  for (int i = 0; i < kPhysicalCount; ++i) v[i] = GetStageParameter(p, PhysicalNames()[i]);
  return v;
}

}  // namespace pzt::identify
