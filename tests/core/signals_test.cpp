#include "pzt/core/signals.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/io/signal_spec.hpp"
#include "support/thrown_message.hpp"

namespace pzt {
namespace {

TEST(core_StepSignal, AtTimeZeroHoldsItsValueFromTheStart) {
  StepSignal step(80.0);
  EXPECT_EQ(step.Value(0.0, Side::kLeft), 80.0);
  EXPECT_EQ(step.Value(0.0, Side::kRight), 80.0);
  EXPECT_EQ(step.NextBreakpoint(0.0), kNoBreakpoint);
}

TEST(core_StepSignal, LaterStepIsAJumpWithABreakpoint) {
  StepSignal step(80.0, 0.3, 10.0);
  EXPECT_EQ(step.Value(0.2), 10.0);
  EXPECT_EQ(step.Value(0.3, Side::kLeft), 10.0);
  EXPECT_EQ(step.Value(0.3, Side::kRight), 80.0);
  EXPECT_EQ(step.NextBreakpoint(0.0), 0.3);
  EXPECT_EQ(step.NextBreakpoint(0.3), kNoBreakpoint);
}

TEST(core_TriangleSignal, RisesToTheAmplitudeAtHalfPeriodAndReturns) {
  TriangleSignal tri(80.0, 2.0);  // period 0.5 s
  EXPECT_DOUBLE_EQ(tri.Value(0.0), 0.0);
  EXPECT_DOUBLE_EQ(tri.Value(0.125), 40.0);
  EXPECT_DOUBLE_EQ(tri.Value(0.25), 80.0);
  EXPECT_DOUBLE_EQ(tri.Value(0.375), 40.0);
  EXPECT_NEAR(tri.Value(0.5), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(tri.At(0.1).slope, 320.0);
  EXPECT_DOUBLE_EQ(tri.At(0.3).slope, -320.0);
  // At the corner the left slope rises and the right one falls.
  EXPECT_DOUBLE_EQ(tri.At(0.25, Side::kLeft).slope, 320.0);
  EXPECT_DOUBLE_EQ(tri.At(0.25, Side::kRight).slope, -320.0);
  EXPECT_DOUBLE_EQ(tri.NextBreakpoint(0.0), 0.25);
  EXPECT_DOUBLE_EQ(tri.NextBreakpoint(0.25), 0.5);
  EXPECT_DOUBLE_EQ(tri.NextBreakpoint(0.26), 0.5);
}

TEST(core_MultisineSignal, SlopeIsTheDerivative) {
  MultisineSignal ms({{10.0, 3.0, 0.2}, {4.0, 17.0, -1.0}}, 5.0);
  for (double t : {0.0, 0.013, 0.4}) {
    const double h = 1e-6;
    const double fd = (ms.Value(t + h) - ms.Value(t - h)) / (2 * h);
    EXPECT_NEAR(ms.At(t).slope, fd, 1e-5 * std::abs(fd) + 1e-6);
  }
  EXPECT_NEAR(ms.Value(0.0), 5.0 + 10.0 * std::sin(0.2) + 4.0 * std::sin(-1.0), 1e-12);
}

TEST(core_ChirpSignal, InstantaneousFrequencySweepsLinearly) {
  ChirpSignal chirp(1.0, 1.0, 21.0, 2.0);
  // At t = 1 s the frequency is 11 Hz: the slope amplitude is 2 pi 11.
  const double t = 1.0, h = 1e-7;
  const double fd = (chirp.Value(t + h) - chirp.Value(t - h)) / (2 * h);
  EXPECT_NEAR(chirp.At(t).slope, fd, 1e-4 * std::abs(fd) + 1e-6);
  double peak = 0;
  for (double tt = 0.99; tt < 1.01; tt += 1e-6) peak = std::max(peak, std::abs(chirp.At(tt).slope));
  EXPECT_NEAR(peak, 2 * M_PI * 11.0, 0.05 * 2 * M_PI * 11.0);
}

TEST(core_SampledSignal, InterpolatesLinearlyAndHoldsTheEnds) {
  SampledSignal s({0.0, 1.0, 3.0}, {0.0, 10.0, 0.0});
  EXPECT_DOUBLE_EQ(s.Value(0.5), 5.0);
  EXPECT_DOUBLE_EQ(s.Value(2.0), 5.0);
  EXPECT_DOUBLE_EQ(s.At(1.0, Side::kLeft).slope, 10.0);
  EXPECT_DOUBLE_EQ(s.At(1.0, Side::kRight).slope, -5.0);
  EXPECT_DOUBLE_EQ(s.Value(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(s.Value(5.0), 0.0);
  EXPECT_DOUBLE_EQ(s.NextBreakpoint(0.0), 1.0);
  EXPECT_DOUBLE_EQ(s.NextBreakpoint(1.0), 3.0);
  EXPECT_THROW(SampledSignal({0.0, 0.0}, {1.0, 2.0}), InvalidArgument);
}

TEST(core_SignalSpec, BuildsEveryKind) {
  EXPECT_DOUBLE_EQ(ParseSignalSpec("step:amplitude=40")->Value(0.0), 40.0);
  EXPECT_DOUBLE_EQ(ParseSignalSpec("triangle:amplitude=80,frequency=1")->Value(0.5), 80.0);
  EXPECT_NEAR(ParseSignalSpec("sine:amplitude=2,frequency=1,offset=3")->Value(0.25), 5.0, 1e-12);
  EXPECT_NEAR(ParseSignalSpec("multisine:amplitudes=1;2,frequencies=1;2")->Value(0.125),
              std::sin(M_PI / 4) + 2 * std::sin(M_PI / 2), 1e-12);
  EXPECT_EQ(ParseSignalSpec("chirp:amplitude=1,f0=1,f1=5,duration=1")->ToJson()["kind"], "chirp");
}

TEST(core_SignalSpec, RejectsBadSpecsWithTheValidChoices) {
  using test_support::MessageOf;
  const std::string kind =
      MessageOf<InvalidArgument>([] { ParseSignalSpec("square:amplitude=1"); });
  EXPECT_NE(kind.find("triangle"), std::string::npos) << kind;
  const std::string key = MessageOf<InvalidArgument>([] { ParseSignalSpec("step:amplitud=1"); });
  EXPECT_NE(key.find("amplitud"), std::string::npos) << key;
  EXPECT_THROW(ParseSignalSpec("step:amplitude=abc"), InvalidArgument);
  EXPECT_THROW(ParseSignalSpec("triangle:frequency=0"), InvalidArgument);
  EXPECT_THROW(ParseSignalSpec("multisine:amplitudes=1;2,frequencies=1"), InvalidArgument);
}

}  // namespace
}  // namespace pzt
