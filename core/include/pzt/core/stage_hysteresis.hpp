#pragma once
// The stage's hysteresis along the applied voltage, for either family the stage can have
// (StageParams::play): the seam through which the loops (stage_loop.hpp, sampled_data.cpp)
// drive a Bouc-Wen or a Prandtl-Ishlinskii plant with the same mechanics, PID, anti-windup,
// indices and integrators.
//
// Both families are exact over a monotone input increment from an anchor, which is what the
// loops ask: h at u_anchor + du (operator()), and the path re-anchored there (Reanchor). The
// equation of motion is the stage's k (d u - h) for both; for PI, h = d u - P[u], so that it
// reads k P[u].

#include <string>

#include <Eigen/Core>

#include "pzt/core/controller.hpp"
#include "pzt/core/hysteresis.hpp"
#include "pzt/core/named_values.hpp"
#include "pzt/core/play_operator.hpp"
#include "pzt/core/stage.hpp"

namespace pzt {

enum class HysteresisFamily { kBoucWen, kPrandtlIshlinskii };
inline constexpr NamedValue<HysteresisFamily> kHysteresisFamilyNames[] = {
    {HysteresisFamily::kBoucWen, "bouc-wen",
     "Bouc-Wen (thesis): h' = alpha d u' - beta |u'| h - gamma u' |h|; feedforward from the "
     "observer's hhat"},
    {HysteresisFamily::kPrandtlIshlinskii, "prandtl-ishlinskii",
     "Prandtl-Ishlinskii: play operators with weights >= 0; feedforward from the exact inverse "
     "operator"}};

inline HysteresisFamily FamilyOf(const StageParams& stage) {
  return stage.play ? HysteresisFamily::kPrandtlIshlinskii : HysteresisFamily::kBoucWen;
}
std::string HysteresisFamilyName(HysteresisFamily family);

// A PI model for this controller: its feedforward is the inverse operator of the reference
// (needs w0 > 0; driven by the reference, not the applied voltage), and there is no observer
// (observer_gain set to 0). Throws InvalidArgument saying what to change.
void CheckPlayModel(const StageParams& model, const ControllerOptions& controller,
                    Eigen::Vector3d* observer_gain);

// dh/du for a linearisation on a branch (direction > 0 rising, < 0 falling). Bouc-Wen: the
// slope at h (HysteresisSlope). PI, whose slope depends on the plays' states rather than on h:
// its two extremes, d - w0 on the falling branch (a small oscillation after a reversal moves
// only the play of threshold 0) and d - sum_j w_j on the rising one (every play moving).
inline double PlantHysteresisSlope(const StageParams& stage,
                                   const HysteresisCoefficients<double>& c, double h_m,
                                   double direction) {
  if (!stage.play) return HysteresisSlope(c, h_m, direction);
  return stage.d_m_per_V -
         (direction > 0 ? stage.play->TotalWeight() : stage.play->weights.front());
}

template <typename T>
class StageHysteresisPath {
 public:
  StageHysteresisPath() = default;
  // Bouc-Wen: h = 0 at the first input u0 (the path starts there). PI: the plays at rest at
  // 0 V, moved to u0 (the start identify's fit assumes).
  StageHysteresisPath(const StageParameters<T>& stage, const HysteresisCoefficients<T>& c,
                      const T& u0)
      : bouc_wen_(c, T(0.0)), d_(stage.d_m_per_V) {
    if (stage.play) {
      play_ = PlayPath<T>(*stage.play, u0);
      h_ = d_ * u0 - play_.anchor_output();
    }
  }

  // h at the anchor.
  const T& anchor() const { return play_.empty() ? bouc_wen_.anchor() : h_; }

  // h after a monotone move of the input by du from the anchor u_anchor.
  T operator()(const T& u_anchor, const T& du) const {
    if (play_.empty()) return bouc_wen_(du);
    const T u = u_anchor + du;
    return d_ * u - play_.Output(u);
  }

  // The anchor moved to u_anchor + du, where the path's h is h_there.
  void Reanchor(const HysteresisCoefficients<T>& c, const T& u_anchor, const T& du,
                const T& h_there) {
    if (play_.empty()) {
      bouc_wen_ = HysteresisFromAnchor<T>(c, h_there);
      return;
    }
    play_.MoveTo(T(u_anchor + du));
    h_ = h_there;
  }

 private:
  HysteresisFromAnchor<T> bouc_wen_;
  PlayPath<T> play_;
  T d_ = T(0.0), h_ = T(0.0);
};

}  // namespace pzt
