#pragma once
// From a gains file to the spec of one exported controller, as `pzt export` and the pipeline
// both do it: the controller the gains were tuned with, with the user's choices on top.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "pzt/core/signals.hpp"
#include "pzt/export/controller_export.hpp"
#include "pzt/export/verify.hpp"

namespace pzt {

struct ExportSettings {
  double sample_time_s = DiscretizationOptions{}.sample_time_s;
  DiscreteMethod integral_method = DiscreteMethod::kTrapezoidal;
  DiscreteMethod derivative_method = DiscreteMethod::kBackwardEuler;
  // Discrete derivative filter Tf [s]; 0: the gains' continuous filter if they had one, else
  // the default Tf = Ts (with a warning).
  double derivative_filter_s = 0.0;
  LengthUnit unit = LengthUnit::kMicrometre;
  std::string dof = "stage_x";
  RosDistro ros_distro = kDefaultRosDistro;
  bool linuxcnc_error_previous_target = false;
  // Replace what the gains file says (unset: keep it).
  std::optional<LoopMode> mode;
  std::optional<ObserverDrive> observer_drive;
  std::optional<AntiWindup> anti_windup;
  std::optional<std::pair<double, double>> u_limit_V;
  std::optional<StageParams> plant;  // default: the gains file's, else the thesis'
  // The reference the loop will follow (default: the gains file's first tuning scenario, else
  // an 80 V step) over [0, t_end_s]: sets the range the ros2 clamps hold for.
  SignalPtr reference;
  double t_end_s = 1.0;
  void Validate() const;
};

struct ExportPlan {
  ExportSpec spec;
  StageParams plant;    // the stage to verify on
  SignalPtr reference;  // resolved
  std::vector<std::string> warnings;
};

ExportPlan PlanExport(const GainsFile& gains, const std::string& gains_path,
                      const ExportSettings& settings);

// The record of a verification, as `pzt export --verify` prints it.
nlohmann::json VerificationToJson(const VerifyResult& result, const VerifyOptions& options,
                                  double sample_time_s);
// Why a verified file must not be deployed, or "": its loop is unstable under the target's law,
// or the index degrades by more than max_degradation_pct (`pzt export --verify` exits 3).
std::string VerifiedExportProblem(const VerifyResult& result, const VerifyOptions& options,
                                  double max_degradation_pct);

}  // namespace pzt
