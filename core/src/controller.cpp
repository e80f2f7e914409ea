#include "pzt/core/controller.hpp"

#include <cmath>

#include "pzt/core/errors.hpp"

namespace pzt {

void ControllerOptions::Validate() const {
  if (!(std::isfinite(derivative_filter_s) && derivative_filter_s >= 0))
    ThrowViolation("ControllerOptions::derivative_filter_s", derivative_filter_s,
                   "finite and >= 0");
  if (std::isnan(u_min_V) || std::isnan(u_max_V) || !(u_min_V < u_max_V))
    ThrowViolation("ControllerOptions::u_min_V", u_min_V,
                   "u_min_V < u_max_V = " + std::to_string(u_max_V));
  if (!(std::isfinite(tracking_time_s) && tracking_time_s >= 0))
    ThrowViolation("ControllerOptions::tracking_time_s", tracking_time_s, "finite and >= 0");
  if (!(slew_rate_V_per_s > 0))
    ThrowViolation("ControllerOptions::slew_rate_V_per_s", slew_rate_V_per_s, "> 0");
  if (!(std::isfinite(slew_tracking_s) && slew_tracking_s > 0))
    ThrowViolation("ControllerOptions::slew_tracking_s", slew_tracking_s, "finite and > 0");
  for (int i = 0; i < 3; ++i)
    if (!(std::isfinite(observer_poles_rad_per_s[i]) && observer_poles_rad_per_s[i] < 0))
      ThrowViolation("ControllerOptions::observer_poles_rad_per_s[" + std::to_string(i) + "]",
                     observer_poles_rad_per_s[i], "finite and < 0 (a stable observer)");
}

void Validate(const PidGains& g) {
  if (!std::isfinite(g.kp)) ThrowViolation("PidGains::kp", g.kp, "finite");
  if (!std::isfinite(g.ki)) ThrowViolation("PidGains::ki", g.ki, "finite");
  if (!std::isfinite(g.kd)) ThrowViolation("PidGains::kd", g.kd, "finite");
}

std::string LoopModeName(LoopMode m) { return NameOf(kLoopModeNames, m); }
LoopMode ParseLoopMode(const std::string& n) { return ParseName(kLoopModeNames, "loop mode", n); }
std::string DerivativeOnName(DerivativeOn d) { return NameOf(kDerivativeOnNames, d); }
DerivativeOn ParseDerivativeOn(const std::string& n) {
  return ParseName(kDerivativeOnNames, "derivative input", n);
}
std::string AntiWindupName(AntiWindup a) { return NameOf(kAntiWindupNames, a); }
AntiWindup ParseAntiWindup(const std::string& n) {
  return ParseName(kAntiWindupNames, "anti-windup", n);
}
std::string ObserverDriveName(ObserverDrive d) { return NameOf(kObserverDriveNames, d); }
ObserverDrive ParseObserverDrive(const std::string& n) {
  return ParseName(kObserverDriveNames, "observer drive", n);
}

double TrackingTime(const ControllerOptions& c, double ki, double kd) {
  if (c.tracking_time_s > 0) return c.tracking_time_s;
  ki = std::abs(ki);
  kd = std::abs(kd);
  if (ki <= 0) return 1.0;
  return kd > 0 ? std::sqrt(kd / ki) : 1.0 / ki;
}

}  // namespace pzt
