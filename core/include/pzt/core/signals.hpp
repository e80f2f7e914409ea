#pragma once
// Reference and input signals of time. Values are volts by convention, but nothing here
// depends on the unit.
//
// A signal is smooth between breakpoints. At a breakpoint its value or slope may jump; the
// integrator steps exactly onto breakpoints and asks for the left limit at the end of a step
// and the right limit at the start of the next, so jumps are seen as jumps.

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace pzt {

enum class Side { kLeft, kRight };

struct SignalSample {
  double value = 0.0;
  double slope = 0.0;  // d value / dt on the requested side
};

class Signal {
 public:
  virtual ~Signal() = default;
  virtual SignalSample At(double t_s, Side side = Side::kRight) const = 0;
  // The first breakpoint strictly after t_s, or +infinity.
  virtual double NextBreakpoint(double t_s) const = 0;
  // Parameters, for result files; {"kind": ..., ...}.
  virtual nlohmann::json ToJson() const = 0;
  // Whether the slope is zero everywhere between breakpoints (steps), which lets a loop driven
  // by the signal be integrated exactly on its linear part (exponential_collocation.hpp).
  virtual bool PiecewiseConstant() const { return false; }
  double Value(double t_s, Side side = Side::kRight) const { return At(t_s, side).value; }
};

using SignalPtr = std::shared_ptr<const Signal>;
constexpr double kNoBreakpoint = std::numeric_limits<double>::infinity();

// Steps from initial_V to final_V at time_s. A step at t = 0 holds final_V from the start (as a
// Simulink step at t = 0 does): nothing sees a jump. A step at t > 0 is a jump.
class StepSignal : public Signal {
 public:
  StepSignal(double final_V, double time_s = 0.0, double initial_V = 0.0);
  SignalSample At(double t_s, Side side = Side::kRight) const override;
  bool PiecewiseConstant() const override { return true; }
  double NextBreakpoint(double t_s) const override;
  nlohmann::json ToJson() const override;

 private:
  double final_V_, time_s_, initial_V_;
};

// The thesis' triangle: offset -> offset + amplitude -> offset once per period, starting at
// offset at t = 0 and peaking at half period.
class TriangleSignal : public Signal {
 public:
  TriangleSignal(double amplitude_V, double frequency_Hz, double offset_V = 0.0);
  SignalSample At(double t_s, Side side = Side::kRight) const override;
  double NextBreakpoint(double t_s) const override;
  nlohmann::json ToJson() const override;

 private:
  double amplitude_V_, frequency_Hz_, offset_V_;
};

struct SineComponent {
  double amplitude_V = 1.0;
  double frequency_Hz = 1.0;
  double phase_rad = 0.0;
};

// offset + sum of amplitude sin(2 pi f t + phase). One component is a sine.
class MultisineSignal : public Signal {
 public:
  MultisineSignal(std::vector<SineComponent> components, double offset_V = 0.0);
  SignalSample At(double t_s, Side side = Side::kRight) const override;
  double NextBreakpoint(double t_s) const override {
    (void)t_s;
    return kNoBreakpoint;
  }
  nlohmann::json ToJson() const override;

 private:
  std::vector<SineComponent> components_;
  double offset_V_;
};

// Linear chirp offset + amplitude sin(2 pi (f0 t + (f1 - f0) t^2 / (2 T))) for t in [0, T],
// holding the phase rate f1 afterwards.
class ChirpSignal : public Signal {
 public:
  ChirpSignal(double amplitude_V, double f0_Hz, double f1_Hz, double duration_s,
              double offset_V = 0.0);
  SignalSample At(double t_s, Side side = Side::kRight) const override;
  double NextBreakpoint(double t_s) const override;
  nlohmann::json ToJson() const override;

 private:
  double amplitude_V_, f0_Hz_, f1_Hz_, duration_s_, offset_V_;
};

// A sampled input between its samples: linear interpolation, or held (a DAC's zero-order hold).
enum class InputHold { kLinear, kZeroOrderHold };

// Piecewise linear through logged samples (strictly increasing times); holds the first value
// before the first sample and the last value after the last one. Every sample is a breakpoint.
class SampledSignal : public Signal {
 public:
  SampledSignal(std::vector<double> t_s, std::vector<double> values, std::string source = "");
  SignalSample At(double t_s, Side side = Side::kRight) const override;
  double NextBreakpoint(double t_s) const override;
  nlohmann::json ToJson() const override;
  const std::vector<double>& times() const { return t_s_; }
  const std::vector<double>& values() const { return values_; }

 private:
  std::vector<double> t_s_, values_;
  std::string source_;
};

}  // namespace pzt
