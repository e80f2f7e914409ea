#include "pzt/core/bouc_wen_oscillator.hpp"

#include <cmath>
#include <string>

#include "pzt/core/errors.hpp"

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

template <typename P>
auto& Field(P& p, const std::string& name) {
  if (name == "m") return p.m_kg;
  if (name == "c") return p.c_Ns_per_m;
  if (name == "k") return p.k_N_per_m;
  if (name == "alpha") return p.alpha_N_per_m;
  if (name == "beta_gamma") return p.beta_gamma_per_m;
  if (name == "beta_delta") return p.beta_delta_per_m;
  throw InvalidArgument("unknown oscillator parameter '" + name +
                        "'; valid: m, c, k, alpha, beta_gamma, beta_delta");
}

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
  static const std::vector<std::string> names = {"m",     "c",          "k",
                                                 "alpha", "beta_gamma", "beta_delta"};
  return names;
}

double GetOscillatorParameter(const OscillatorParams& p, const std::string& name) {
  return Field(p, name);
}

void SetOscillatorParameter(OscillatorParams& p, const std::string& name, double value) {
  Field(p, name) = value;
}

void OscillatorSimulationOptions::Validate() const {
  integrator.Validate();
  if (!(divergence_limit_m > 0))
    ThrowViolation("OscillatorSimulationOptions::divergence_limit_m", divergence_limit_m,
                   "divergence_limit_m > 0");
}

}  // namespace pzt
