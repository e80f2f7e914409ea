#include "pzt/models/bouc_wen_oscillator.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "pzt/core/errors.hpp"
#include "pzt/core/named_fields.hpp"
#include "pzt/core/named_values.hpp"
#include "pzt/io/json_io.hpp"

namespace pzt {

namespace {

void RequireFinite(const std::string& name, double value) {
  if (!std::isfinite(value))
    ThrowViolation("OscillatorParams::" + name, value, name + " is finite");
}

void RequirePositive(const std::string& name, double value) {
  RequireFinite(name, value);
  if (!(value > 0)) ThrowViolation("OscillatorParams::" + name, value, name + " > 0");
}

const NamedField<OscillatorParams> kOscillatorFields[] = {
    {"m", &OscillatorParams::m_kg},
    {"c", &OscillatorParams::c_Ns_per_m},
    {"k", &OscillatorParams::k_N_per_m},
    {"alpha", &OscillatorParams::alpha_N_per_m},
    {"beta_gamma", &OscillatorParams::beta_gamma_per_m},
    {"beta_delta", &OscillatorParams::beta_delta_per_m},
};

}  // namespace

void Validate(const OscillatorParams& p) {
  RequirePositive("m", p.m_kg);
  RequireFinite("c", p.c_Ns_per_m);
  if (p.c_Ns_per_m < 0) ThrowViolation("OscillatorParams::c", p.c_Ns_per_m, "c >= 0");
  RequirePositive("k", p.k_N_per_m);
  RequirePositive("alpha", p.alpha_N_per_m);
  RequireFinite("beta_gamma", p.beta_gamma_per_m);
  RequireFinite("beta_delta", p.beta_delta_per_m);
  if (p.nu != 1.0)
    ThrowViolation("OscillatorParams::nu", p.nu, "nu = 1 (the exact hysteresis update)");
}

const std::vector<std::string>& OscillatorParameterNames() {
  static const std::vector<std::string> names = FieldNames(kOscillatorFields);
  return names;
}

double GetOscillatorParameter(const OscillatorParams& p, const std::string& name) {
  return FieldByName(p, kOscillatorFields, name, "oscillator parameter");
}

void SetOscillatorParameter(OscillatorParams& p, const std::string& name, double value) {
  FieldByName(p, kOscillatorFields, name, "oscillator parameter") = value;
}

nlohmann::json OscillatorToJson(const OscillatorParams& p) {
  nlohmann::json j = nlohmann::json::object();
  for (const std::string& name : OscillatorParameterNames())
    j[name] = GetOscillatorParameter(p, name);
  return j;
}

OscillatorParams OscillatorFromJson(const nlohmann::json& j_in, const std::string& file) {
  if (!j_in.is_object())
    throw InputError(file, 0, "", "expected a JSON object of oscillator parameters");
  const bool fit_file = j_in.contains("parameters");
  const nlohmann::json& j = fit_file ? j_in.at("parameters") : j_in;
  if (!j.is_object()) throw InputError(file, 0, "parameters", "expected an object");
  if (j_in.contains("model") && j_in.at("model") != kOscillatorModelTag)
    throw InputError(file, 0, "model",
                     "is " + JsonForMessage(j_in.at("model")) + "; expected \"" +
                         kOscillatorModelTag + "\" (the file describes another model)");
  OscillatorParams p;
  const auto& names = OscillatorParameterNames();
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (std::find(names.begin(), names.end(), it.key()) == names.end())
      throw InputError(
          file, 0, (fit_file ? "parameters." : "") + it.key(),
          "unknown oscillator parameter; valid: " + JoinNames(OscillatorParameterNames()));
    SetOscillatorParameter(p, it.key(), RequireNumber(j, it.key(), file));
  }
  try {
    Validate(p);
  } catch (const InvalidArgument& e) {
    throw InputError(file, 0, "", e.what());
  }
  return p;
}

void OscillatorSimulationOptions::Validate() const {
  integrator.Validate();
  if (!(divergence_limit_m > 0))
    ThrowViolation("OscillatorSimulationOptions::divergence_limit_m", divergence_limit_m,
                   "divergence_limit_m > 0");
  if (fixed_substeps < 0)
    ThrowViolation("OscillatorSimulationOptions::fixed_substeps", fixed_substeps,
                   ">= 0 (0: the adaptive method)");
}

}  // namespace pzt
