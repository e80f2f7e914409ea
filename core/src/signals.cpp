#include "pzt/core/signals.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>

#include "pzt/core/errors.hpp"

namespace pzt {

namespace {
constexpr double kPi = 3.14159265358979323846;

void RequireFinite(const std::string& where, double v) {
  if (!std::isfinite(v)) ThrowViolation(where, v, "finite");
}
void RequirePositive(const std::string& where, double v) {
  RequireFinite(where, v);
  if (!(v > 0)) ThrowViolation(where, v, "> 0");
}
}  // namespace

// ---- step
StepSignal::StepSignal(double final_V, double time_s, double initial_V)
    : final_V_(final_V), time_s_(time_s), initial_V_(initial_V) {
  RequireFinite("step amplitude", final_V);
  RequireFinite("step initial", initial_V);
  RequireFinite("step time", time_s);
  if (time_s < 0) ThrowViolation("step time", time_s, ">= 0");
}

SignalSample StepSignal::At(double t, Side side) const {
  if (t > time_s_ || (t == time_s_ && (side == Side::kRight || time_s_ == 0.0)))
    return {final_V_, 0.0};
  return {initial_V_, 0.0};
}

double StepSignal::NextBreakpoint(double t) const {
  return (time_s_ > 0 && t < time_s_) ? time_s_ : kNoBreakpoint;
}

nlohmann::json StepSignal::ToJson() const {
  return {
      {"kind", "step"}, {"amplitude_V", final_V_}, {"time_s", time_s_}, {"initial_V", initial_V_}};
}

// ---- triangle
TriangleSignal::TriangleSignal(double amplitude_V, double frequency_Hz, double offset_V)
    : amplitude_V_(amplitude_V), frequency_Hz_(frequency_Hz), offset_V_(offset_V) {
  RequireFinite("triangle amplitude", amplitude_V);
  RequirePositive("triangle frequency", frequency_Hz);
  RequireFinite("triangle offset", offset_V);
}

SignalSample TriangleSignal::At(double t, Side side) const {
  // Phase in half periods; the signal rises on even halves and falls on odd ones.
  const double half = 2.0 * frequency_Hz_ * std::max(t, 0.0);
  double k = std::floor(half);
  double frac = half - k;
  if (frac == 0.0 && side == Side::kLeft && half > 0) {
    k -= 1.0;
    frac = 1.0;
  }
  const bool rising = std::fmod(k, 2.0) == 0.0;
  const double slope = 2.0 * frequency_Hz_ * amplitude_V_;
  const double value = rising ? frac : 1.0 - frac;
  return {offset_V_ + amplitude_V_ * value, rising ? slope : -slope};
}

double TriangleSignal::NextBreakpoint(double t) const {
  const double half_period = 0.5 / frequency_Hz_;
  const double k = std::floor(std::max(t, 0.0) / half_period);
  double next = (k + 1.0) * half_period;
  if (next <= t) next += half_period;
  return next;
}

nlohmann::json TriangleSignal::ToJson() const {
  return {{"kind", "triangle"},
          {"amplitude_V", amplitude_V_},
          {"frequency_Hz", frequency_Hz_},
          {"offset_V", offset_V_}};
}

// ---- multisine
MultisineSignal::MultisineSignal(std::vector<SineComponent> components, double offset_V)
    : components_(std::move(components)), offset_V_(offset_V) {
  if (components_.empty()) throw InvalidArgument("multisine: at least one component is needed");
  for (const auto& c : components_) {
    RequireFinite("sine amplitude", c.amplitude_V);
    RequirePositive("sine frequency", c.frequency_Hz);
    RequireFinite("sine phase", c.phase_rad);
  }
  RequireFinite("sine offset", offset_V);
}

SignalSample MultisineSignal::At(double t, Side) const {
  SignalSample s{offset_V_, 0.0};
  for (const auto& c : components_) {
    const double w = 2.0 * kPi * c.frequency_Hz;
    s.value += c.amplitude_V * std::sin(w * t + c.phase_rad);
    s.slope += c.amplitude_V * w * std::cos(w * t + c.phase_rad);
  }
  return s;
}

nlohmann::json MultisineSignal::ToJson() const {
  nlohmann::json comps = nlohmann::json::array();
  for (const auto& c : components_)
    comps.push_back({{"amplitude_V", c.amplitude_V},
                     {"frequency_Hz", c.frequency_Hz},
                     {"phase_rad", c.phase_rad}});
  return {{"kind", components_.size() == 1 ? "sine" : "multisine"},
          {"offset_V", offset_V_},
          {"components", comps}};
}

// ---- chirp
ChirpSignal::ChirpSignal(double amplitude_V, double f0_Hz, double f1_Hz, double duration_s,
                         double offset_V)
    : amplitude_V_(amplitude_V),
      f0_Hz_(f0_Hz),
      f1_Hz_(f1_Hz),
      duration_s_(duration_s),
      offset_V_(offset_V) {
  RequireFinite("chirp amplitude", amplitude_V);
  RequirePositive("chirp f0", f0_Hz);
  RequirePositive("chirp f1", f1_Hz);
  RequirePositive("chirp duration", duration_s);
  RequireFinite("chirp offset", offset_V);
}

SignalSample ChirpSignal::At(double t, Side side) const {
  const double tc = std::max(0.0, t);
  const double rate = (f1_Hz_ - f0_Hz_) / duration_s_;
  double phase, freq;
  if (tc < duration_s_ || (tc == duration_s_ && side == Side::kLeft)) {
    phase = 2.0 * kPi * (f0_Hz_ * tc + 0.5 * rate * tc * tc);
    freq = f0_Hz_ + rate * tc;
  } else {
    const double end_phase =
        2.0 * kPi * (f0_Hz_ * duration_s_ + 0.5 * rate * duration_s_ * duration_s_);
    phase = end_phase + 2.0 * kPi * f1_Hz_ * (tc - duration_s_);
    freq = f1_Hz_;
  }
  return {offset_V_ + amplitude_V_ * std::sin(phase),
          amplitude_V_ * 2.0 * kPi * freq * std::cos(phase)};
}

double ChirpSignal::NextBreakpoint(double t) const {
  return t < duration_s_ ? duration_s_ : kNoBreakpoint;
}

nlohmann::json ChirpSignal::ToJson() const {
  return {{"kind", "chirp"}, {"amplitude_V", amplitude_V_}, {"f0_Hz", f0_Hz_},
          {"f1_Hz", f1_Hz_}, {"duration_s", duration_s_},   {"offset_V", offset_V_}};
}

// ---- sampled
SampledSignal::SampledSignal(std::vector<double> t_s, std::vector<double> values,
                             std::string source)
    : t_s_(std::move(t_s)), values_(std::move(values)), source_(std::move(source)) {
  if (t_s_.size() != values_.size())
    throw InvalidArgument("sampled signal: " + std::to_string(t_s_.size()) + " times but " +
                          std::to_string(values_.size()) + " values");
  if (t_s_.size() < 2) throw InvalidArgument("sampled signal: at least two samples are needed");
  // The messages are built only for a bad sample: a log has millions, and identify builds a
  // signal per prediction.
  for (size_t i = 0; i < t_s_.size(); ++i) {
    if (!std::isfinite(t_s_[i])) RequireFinite("sampled signal time " + std::to_string(i), t_s_[i]);
    if (!std::isfinite(values_[i]))
      RequireFinite("sampled signal value " + std::to_string(i), values_[i]);
    if (i > 0 && !(t_s_[i] > t_s_[i - 1]))
      ThrowViolation("sampled signal time " + std::to_string(i), t_s_[i],
                     "strictly increasing (previous " + std::to_string(t_s_[i - 1]) + ")");
  }
}

SignalSample SampledSignal::At(double t, Side side) const {
  const size_t n = t_s_.size();
  if (t < t_s_.front() || (t == t_s_.front() && side == Side::kLeft)) return {values_.front(), 0.0};
  if (t > t_s_.back() || (t == t_s_.back() && side == Side::kRight)) return {values_.back(), 0.0};
  // Segment [i, i + 1] containing t; at a sample, the one on the requested side.
  size_t i;
  if (side == Side::kRight) {
    i = static_cast<size_t>(std::upper_bound(t_s_.begin(), t_s_.end(), t) - t_s_.begin()) - 1;
  } else {
    i = static_cast<size_t>(std::lower_bound(t_s_.begin(), t_s_.end(), t) - t_s_.begin()) - 1;
  }
  i = std::min(i, n - 2);
  const double slope = (values_[i + 1] - values_[i]) / (t_s_[i + 1] - t_s_[i]);
  return {values_[i] + slope * (t - t_s_[i]), slope};
}

double SampledSignal::NextBreakpoint(double t) const {
  auto it = std::upper_bound(t_s_.begin(), t_s_.end(), t);
  return it == t_s_.end() ? kNoBreakpoint : *it;
}

nlohmann::json SampledSignal::ToJson() const {
  return {{"kind", "sampled"},
          {"source", source_},
          {"samples", t_s_.size()},
          {"t_begin_s", t_s_.front()},
          {"t_end_s", t_s_.back()}};
}

}  // namespace pzt
