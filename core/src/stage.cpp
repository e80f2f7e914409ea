#include "pzt/core/stage.hpp"

#include <cmath>
#include <string>

#include "pzt/core/errors.hpp"
#include "pzt/core/named_fields.hpp"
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
  if (p.play) p.play->Validate();
}

double HysteresisSaturation_m(const StageParams& p) {
  return p.alpha * p.d_m_per_V / (p.beta_per_V + p.gamma_per_V);
}

namespace {
const NamedField<StageParams> kStageFields[] = {
    {"m", &StageParams::m_kg},
    {"b", &StageParams::b_Ns_per_m},
    {"k", &StageParams::k_N_per_m},
    {"d", &StageParams::d_m_per_V},
    {"alpha", &StageParams::alpha},
    {"beta", &StageParams::beta_per_V},
    {"gamma", &StageParams::gamma_per_V},
    {"n", &StageParams::n},
};
}  // namespace

const std::vector<std::string>& StageParameterNames() {
  static const std::vector<std::string> names = FieldNames(kStageFields);
  return names;
}

double GetStageParameter(const StageParams& p, const std::string& name) {
  return FieldByName(p, kStageFields, name, "stage parameter");
}
void SetStageParameter(StageParams& p, const std::string& name, double value) {
  FieldByName(p, kStageFields, name, "stage parameter") = value;
}

}  // namespace pzt
