#pragma once
// Options of the stage controller (thesis section 5.3): the feedforward
//   u_ff = u_ref + hhat / d
// from the hysteresis observer, and a parallel-form PID on the error in volts
//   e = u_ref - x / d,   u_pid = Kp e + Ki int e dt + Kd e'
// with the loop modes open loop (u = u_ref), feedforward (u = u_ff), PID (u = u_pid) and
// hybrid (u = u_ff + u_pid).

#include <array>
#include <limits>
#include <string>

#include "pzt/core/named_values.hpp"

namespace pzt {

enum class LoopMode { kOpenLoop, kFeedforward, kPid, kHybrid };
enum class DerivativeOn { kError, kMeasurement };
// kClamping stops integrating while the output is saturated and the error pushes further
// into saturation; kBackCalculation feeds (u_sat - u_cmd) / tracking_time_s back into the
// integrator state.
enum class AntiWindup { kNone, kClamping, kBackCalculation };
// The thesis drives the observer with the reference voltage (its numbers come out that way);
// driving it with the applied voltage makes hhat equal h up to the tiny gain L3.
enum class ObserverDrive { kReference, kAppliedVoltage };

inline constexpr NamedValue<LoopMode> kLoopModeNames[] = {{LoopMode::kOpenLoop, "open-loop"},
                                                          {LoopMode::kFeedforward, "feedforward"},
                                                          {LoopMode::kPid, "pid"},
                                                          {LoopMode::kHybrid, "hybrid"}};
inline constexpr NamedValue<DerivativeOn> kDerivativeOnNames[] = {
    {DerivativeOn::kError, "error"}, {DerivativeOn::kMeasurement, "measurement"}};
inline constexpr NamedValue<AntiWindup> kAntiWindupNames[] = {
    {AntiWindup::kNone, "none"},
    {AntiWindup::kClamping, "clamping"},
    {AntiWindup::kBackCalculation, "back-calculation"}};
inline constexpr NamedValue<ObserverDrive> kObserverDriveNames[] = {
    {ObserverDrive::kReference, "reference"}, {ObserverDrive::kAppliedVoltage, "applied"}};

template <typename T>
struct PidGainsT {
  T kp = T(62.61);    // [V/V]      default: thesis table 5.3, ITSE+AE row
  T ki = T(80.0102);  // [V/(V s)]
  T kd = T(0.0301);   // [V s/V]
};
using PidGains = PidGainsT<double>;

struct ControllerOptions {
  LoopMode mode = LoopMode::kHybrid;
  DerivativeOn derivative_on = DerivativeOn::kError;
  // Time constant Tf of the derivative filter Kd s / (Tf s + 1) [s]; 0 = ideal derivative,
  // computed exactly from the velocity state and the reference slope.
  double derivative_filter_s = 0.0;
  double u_min_V = -std::numeric_limits<double>::infinity();  // amplifier output limits [V]
  double u_max_V = std::numeric_limits<double>::infinity();
  AntiWindup anti_windup = AntiWindup::kClamping;
  // Back-calculation time constant [s]; 0 picks sqrt(Kd / Ki) (or 1 / Ki without Kd).
  double tracking_time_s = 0.0;
  // Amplifier slew-rate limit [V/s]; infinity = none. With a limit the amplifier output is a
  // state that follows the command with time constant slew_tracking_s, at most this fast.
  double slew_rate_V_per_s = std::numeric_limits<double>::infinity();
  double slew_tracking_s = 1e-5;
  ObserverDrive observer_drive = ObserverDrive::kReference;
  std::array<double, 3> observer_poles_rad_per_s = {-10.0, -11.0, -12.0};

  bool UsesFeedforward() const {
    return mode == LoopMode::kFeedforward || mode == LoopMode::kHybrid;
  }
  bool UsesPid() const { return mode == LoopMode::kPid || mode == LoopMode::kHybrid; }
  bool Saturates() const {
    return u_min_V > -std::numeric_limits<double>::infinity() ||
           u_max_V < std::numeric_limits<double>::infinity();
  }
  bool SlewLimited() const { return slew_rate_V_per_s < std::numeric_limits<double>::infinity(); }
  void Validate() const;
};

void Validate(const PidGains& gains);

// The back-calculation time constant Tt [s] of these options and gains (|Ki|, |Kd|): the
// options' tracking_time_s if > 0, else sqrt(Kd / Ki), 1 / Ki without Kd, 1 s without Ki.
double TrackingTime(const ControllerOptions& options, double ki, double kd);

std::string LoopModeName(LoopMode mode);  // "open-loop", "feedforward", "pid", "hybrid"
LoopMode ParseLoopMode(const std::string& name);
std::string DerivativeOnName(DerivativeOn on);
DerivativeOn ParseDerivativeOn(const std::string& name);
std::string AntiWindupName(AntiWindup aw);
AntiWindup ParseAntiWindup(const std::string& name);
std::string ObserverDriveName(ObserverDrive drive);
ObserverDrive ParseObserverDrive(const std::string& name);

}  // namespace pzt
