#pragma once
// Which parameters a fit estimates, their start values, fixed values and bounds, for one model
// (model.hpp). Physical parameters are the model's and are shared by all logs; per-log
// nuisance parameters are offset [m] added to the output, drift [m/s] a linear sensor drift,
// delay [s] by which the output lags the input, then the model's initial states (x0, v0, h0
// for the stage), which the initial-state kind uses: rest the memory state only, estimate all,
// zero-history none.

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pzt/identify/model.hpp"

namespace pzt::identify {

struct ParameterSetting {
  bool free = true;
  // Start value of a free parameter, value of a fixed one; NaN: the default start decides.
  double value = std::numeric_limits<double>::quiet_NaN();
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  bool HasValue() const { return std::isfinite(value); }
};

struct ParameterSpec {
  // Defaults from the model (its fixed-by-default parameters, k = 3e5 N/m for the stage);
  // offset and the memory state free, drift and delay fixed at 0.
  explicit ParameterSpec(ModelPtr model = FindModel(kDefaultModel));
  ModelPtr model;
  std::vector<ParameterSetting> physical;  // model->Parameters() order
  std::vector<ParameterSetting> nuisance;  // NuisanceNames() order
  std::vector<std::string> NuisanceNames() const;

  // By name: a model parameter or a nuisance name.
  void Free(const std::string& name);
  void Fix(const std::string& name, double value);
  void SetStart(const std::string& name, double value);
  void SetBounds(const std::string& name, double lower, double upper);
  ParameterSetting& Setting(const std::string& name);
  const ParameterSetting& Setting(const std::string& name) const;
  bool IsNuisance(const std::string& name) const;

  // Throws InvalidArgument naming the violated constraint: a free set the model refuses (with
  // its explanation), nothing free, lower >= upper, a non-positive bound or value of a positive
  // parameter, a fixed value or start outside its bounds.
  void Validate() const;
  // The model's note on what is estimated relative to what, for the output ("" if none).
  std::string IdentifiabilityNote() const;
  // Whether nuisance slot i is estimated for a log starting as `kind`.
  bool NuisanceFree(size_t i, InitialStateKind kind) const;
};

// Applies a JSON spec {"free": [names], "fix": {name: value}, "start": {name: value},
// "bounds": {name: [lo, hi]}}; errors name the file and field.
void ApplySpecJson(const nlohmann::json& j, const std::string& file, ParameterSpec* spec);
// Applies "name=value" (fix, start) or "name=lo:hi" (bounds) from the command line.
void ApplyAssignment(const std::string& text, const std::string& what, ParameterSpec* spec);

}  // namespace pzt::identify
