#include "pzt/core/stage_hysteresis.hpp"

#include "pzt/core/errors.hpp"

namespace pzt {

std::string HysteresisFamilyName(HysteresisFamily family) {
  return NameOf(kHysteresisFamilyNames, family);
}

void CheckPlayModel(const StageParams& model, const ControllerOptions& controller,
                    Eigen::Vector3d* observer_gain) {
  if (!model.play) return;
  if (controller.UsesFeedforward()) {
    if (!model.play->Invertible())
      throw InvalidArgument(
          "the Prandtl-Ishlinskii model has w0 = " + std::to_string(model.play->weights[0]) +
          " (or a negative weight): its operator is not invertible, so there is no feedforward; "
          "use --mode pid, or refit");
    if (controller.observer_drive != ObserverDrive::kReference)
      throw InvalidArgument(
          "--observer-drive applied: a Prandtl-Ishlinskii model's feedforward is the inverse "
          "operator of the reference, with no observer; use --observer-drive reference");
  }
  if (observer_gain) observer_gain->setZero();
}

}  // namespace pzt
