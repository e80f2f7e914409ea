#include "pzt/core/stage.hpp"

#include <cmath>
#include <string>

#include "pzt/core/errors.hpp"
#include "pzt/core/named_values.hpp"

namespace pzt {

namespace {

void RequireFinite(const char* name, double value) {
  if (!std::isfinite(value))
    ThrowViolation(std::string("StageParams::") + name, value, std::string(name) + " is finite");
}

void RequirePositive(const char* name, double value) {
  RequireFinite(name, value);
  if (!(value > 0))
    ThrowViolation(std::string("StageParams::") + name, value, std::string(name) + " > 0");
}

}  // namespace

void Validate(const StageParams& p) {
  RequirePositive("m", p.m_kg);
  RequireFinite("b", p.b_Ns_per_m);
  if (p.b_Ns_per_m < 0) ThrowViolation("StageParams::b", p.b_Ns_per_m, "b >= 0");
  RequirePositive("k", p.k_N_per_m);
  RequirePositive("d", p.d_m_per_V);
  RequirePositive("alpha", p.alpha);
  RequireFinite("beta", p.beta_per_V);
  RequireFinite("gamma", p.gamma_per_V);
  if (!(p.beta_per_V + p.gamma_per_V > 0))
    ThrowViolation("StageParams::beta + gamma", p.beta_per_V + p.gamma_per_V,
                   "beta + gamma > 0 (otherwise h never saturates)");
  RequireFinite("n", p.n);
  if (p.n < 1) ThrowViolation("StageParams::n", p.n, "n >= 1");
}

double HysteresisSaturation_m(const StageParams& p) {
  return p.alpha * p.d_m_per_V / (p.beta_per_V + p.gamma_per_V);
}

const std::vector<std::string>& StageParameterNames() {
  static const std::vector<std::string> names = {"m", "b", "k", "d", "alpha", "beta", "gamma", "n"};
  return names;
}

namespace {
template <typename P>
auto& Field(P& p, const std::string& name) {
  if (name == "m") return p.m_kg;
  if (name == "b") return p.b_Ns_per_m;
  if (name == "k") return p.k_N_per_m;
  if (name == "d") return p.d_m_per_V;
  if (name == "alpha") return p.alpha;
  if (name == "beta") return p.beta_per_V;
  if (name == "gamma") return p.gamma_per_V;
  if (name == "n") return p.n;
  throw InvalidArgument("unknown stage parameter '" + name +
                        "'; valid: " + JoinNames(StageParameterNames()));
}
}  // namespace

double GetStageParameter(const StageParams& p, const std::string& name) { return Field(p, name); }
void SetStageParameter(StageParams& p, const std::string& name, double value) {
  Field(p, name) = value;
}

}  // namespace pzt
