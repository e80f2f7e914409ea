// The Prandtl-Ishlinskii stage in JSON (StageParams::play): read from a fit.json of
// `pzt identify --model pi` or from the explicit form StageToJson writes.

#include <cmath>
#include <memory>
#include <string>

#include "pzt/core/errors.hpp"
#include "pzt/io/json_io.hpp"

namespace pzt {

using nlohmann::json;

namespace {

std::vector<double> NumberArray(const json& j, const std::string& key, const std::string& file) {
  if (!j.contains(key) || !j.at(key).is_array())
    throw InputError(file, 0, key, "missing or not an array of numbers");
  std::vector<double> out;
  for (const json& v : j.at(key)) {
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      throw InputError(file, 0, key, "expected finite numbers, found " + JsonForMessage(v));
    out.push_back(v.get<double>());
  }
  return out;
}

}  // namespace

double PlayNominalGain(const PlayOperator& op, double r_max_V) {
  double d = 0.0;
  for (size_t j = 0; j < op.weights.size(); ++j)
    d += op.weights[j] * std::max(0.0, 1.0 - op.thresholds[j] / r_max_V);
  return d;
}

std::string PlayTermTheLoopsDoNotCarry(const json& parameters) {
  for (auto it = parameters.begin(); it != parameters.end(); ++it)
    if ((it.key() == "g2" || it.key().rfind("creep_", 0) == 0) && it.value().is_number() &&
        it.value().get<double>() != 0.0)
      return it.key();
  return "";
}

StageParams PlayStageFromJson(const json& j, const std::string& file) {
  StageParams p;
  auto op = std::make_shared<PlayOperator>();
  if (j.contains("parameters")) {  // a fit.json of `pzt identify --model pi`
    const json& q = j.at("parameters");
    const std::string at = "parameters.";
    auto number = [&](const std::string& key) {
      try {
        return RequireNumber(q, key, file);
      } catch (const InputError&) {
        throw InputError(file, 0, at + key, "missing or not a finite number");
      }
    };
    p.m_kg = number("m");
    p.b_Ns_per_m = number("b");
    p.k_N_per_m = number("k");
    const double r_max_V = number("r_max");
    int count = 0;
    while (q.contains("w" + std::to_string(count))) ++count;
    if (count == 0 || !(r_max_V > 0))
      throw InputError(file, 0, at + "w0", "a pi fit needs weights w0.. and r_max > 0");
    for (int i = 0; i < count; ++i) {
      op->thresholds.push_back(r_max_V * i / count);
      op->weights.push_back(number("w" + std::to_string(i)));
    }
    // The loops take the operator and the mechanics; the even term and creep are not in them.
    if (const std::string term = PlayTermTheLoopsDoNotCarry(q); !term.empty())
      throw InputError(file, 0, at + term,
                       "is " + JsonForMessage(q.at(term)) +
                           "; tune, simulate and export take the Prandtl-Ishlinskii operator "
                           "without the even term and creep: refit with them fixed at 0 "
                           "(the default of pzt identify --model pi)");
    p.d_m_per_V = PlayNominalGain(*op, r_max_V);
  } else {  // StageToJson's form
    p.m_kg = RequireNumber(j, "m", file);
    p.b_Ns_per_m = RequireNumber(j, "b", file);
    p.k_N_per_m = RequireNumber(j, "k", file);
    p.d_m_per_V = RequireNumber(j, "d", file);
    op->thresholds = NumberArray(j, "thresholds_V", file);
    op->weights = NumberArray(j, "weights_m_per_V", file);
  }
  try {
    op->Validate();
    p.play = op;
    Validate(p);
  } catch (const InvalidArgument& e) {
    throw InputError(file, 0, "", e.what());
  }
  return p;
}

json PlayStageToJson(const StageParams& p) {
  return {{"model", "pi"},
          {"m", p.m_kg},
          {"b", p.b_Ns_per_m},
          {"k", p.k_N_per_m},
          {"d", p.d_m_per_V},
          {"thresholds_V", p.play->thresholds},
          {"weights_m_per_V", p.play->weights}};
}

}  // namespace pzt
