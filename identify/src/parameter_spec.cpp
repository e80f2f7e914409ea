#include "pzt/identify/parameter_spec.hpp"

#include <algorithm>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/parse.hpp"

namespace pzt::identify {

ParameterSpec::ParameterSpec(ModelPtr m) : model(std::move(m)) {
  for (const ParameterInfo& info : model->Parameters()) {
    ParameterSetting s;
    s.free = info.free_by_default;
    if (!s.free && !info.from_logs) s.value = info.default_value;
    s.lower = info.lower;
    s.upper = info.upper;
    physical.push_back(s);
  }
  nuisance.resize(kNuisanceBase + model->InitialStates().size());
  for (int i : {kDrift, kDelay}) {
    nuisance[i].free = false;
    nuisance[i].value = 0.0;
  }
  nuisance[kDelay].lower = 0.0;  // an output cannot lead its input
}

std::vector<std::string> ParameterSpec::NuisanceNames() const {
  std::vector<std::string> names(BaseNuisanceNames().begin(), BaseNuisanceNames().end());
  for (const ParameterInfo& info : model->InitialStates()) names.push_back(info.name);
  return names;
}

bool ParameterSpec::IsNuisance(const std::string& name) const {
  const auto names = NuisanceNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

bool ParameterSpec::NuisanceFree(size_t i, InitialStateKind kind) const {
  if (!nuisance[i].free) return false;
  if (i < kNuisanceBase) return true;
  if (kind == InitialStateKind::kZeroHistory) return false;
  return kind == InitialStateKind::kEstimate ||
         model->InitialStates()[i - kNuisanceBase].free_by_default;
}

ParameterSetting& ParameterSpec::Setting(const std::string& name) {
  const auto& params = model->Parameters();
  for (size_t i = 0; i < params.size(); ++i)
    if (params[i].name == name) return physical[i];
  const auto names = NuisanceNames();
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return nuisance[i];
  std::string valid;
  for (const auto& p : params) valid += (valid.empty() ? "" : ", ") + p.name;
  for (const auto& n : names) valid += ", " + n;
  throw InvalidArgument("unknown parameter '" + name + "' of model " + model->Tag() +
                        "; valid: " + valid);
}

const ParameterSetting& ParameterSpec::Setting(const std::string& name) const {
  return const_cast<ParameterSpec*>(this)->Setting(name);
}

void ParameterSpec::Free(const std::string& name) { Setting(name).free = true; }

void ParameterSpec::Fix(const std::string& name, double value) {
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
  bool any_free = false;
  auto check = [&](const std::string& name, const ParameterSetting& s, bool positive,
                   bool from_logs = false) {
    any_free = any_free || s.free;
    const std::string where = "ParameterSpec::" + name;
    if (!(s.lower < s.upper))
      ThrowViolation(where + ".lower", s.lower, "lower < upper (" + std::to_string(s.upper) + ")");
    if (positive && std::isfinite(s.lower) && s.lower < 0)
      ThrowViolation(where + ".lower", s.lower, "lower >= 0 (the parameter is positive)");
    if (!s.free && !s.HasValue() && !from_logs)
      ThrowViolation(where + ".value", s.value, "a fixed parameter has a finite value");
    if (s.HasValue() && positive && !(s.value > 0))
      ThrowViolation(where + ".value", s.value, "> 0");
    if (s.HasValue() && (s.value < s.lower || s.value > s.upper))
      ThrowViolation(
          where + ".value", s.value,
          "within the bounds [" + std::to_string(s.lower) + ", " + std::to_string(s.upper) + "]");
  };
  const auto& params = model->Parameters();
  std::vector<bool> free;
  std::vector<double> values;
  for (size_t i = 0; i < params.size(); ++i) {
    check(params[i].name, physical[i], params[i].positive, params[i].from_logs);
    free.push_back(physical[i].free);
    values.push_back(physical[i].HasValue() ? physical[i].value : params[i].default_value);
  }
  model->CheckFreeSet(free, values);
  const auto names = NuisanceNames();
  for (size_t i = 0; i < names.size(); ++i) check(names[i], nuisance[i], false);
  if (nuisance[kDelay].lower < 0)
    ThrowViolation("ParameterSpec::delay.lower", nuisance[kDelay].lower,
                   "lower >= 0 (an output cannot lead its input)");
  if (!any_free) throw InvalidArgument("ParameterSpec: no parameter is free; nothing to fit");
}

std::string ParameterSpec::IdentifiabilityNote() const {
  std::vector<bool> free;
  std::vector<double> values;
  for (size_t i = 0; i < physical.size(); ++i) {
    free.push_back(physical[i].free);
    values.push_back(physical[i].HasValue() ? physical[i].value
                                            : model->Parameters()[i].default_value);
  }
  return model->CheckFreeSet(free, values);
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
    spec->SetBounds(name, lo.empty() ? -INFINITY : ToDouble(lo, context),
                    hi.empty() ? INFINITY : ToDouble(hi, context));
  } else if (what == "--start") {
    spec->SetStart(name, ToDouble(value, context));
  } else {
    spec->Fix(name, ToDouble(value, context));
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
          throw InputError(file, 0, key, "expected names, found " + JsonForMessage(name));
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

}  // namespace pzt::identify
