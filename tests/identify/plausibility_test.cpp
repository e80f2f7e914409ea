#include "pzt/identify/plausibility.hpp"

#include <gtest/gtest.h>

namespace pzt::identify {
namespace {

// 100 samples at interval_s, rising linearly to peak_m.
StageLog Log(double interval_s, double peak_m) {
  StageLog log;
  log.file = "log.csv";
  for (int i = 0; i < 100; ++i) {
    log.t_s.push_back(i * interval_s);
    log.u_V.push_back(i);
    log.y_m.push_back(peak_m * i / 99.0);
  }
  return log;
}

TEST(identify_Plausibility, TheThesisStageAt10kHzRaisesNothing) {
  EXPECT_TRUE(ImplausibleUnitWarnings(StageParams{}, {Log(1e-4, 20e-6)}).empty());
}

// What a fit of that log gives with its time column in ms labelled t_s: times 1000x too
// long, so the mass (k fixed) comes out 1e6 times too large.
TEST(identify_Plausibility, TimeInMillisecondsLabelledSecondsIsNamed) {
  StageParams p;
  p.m_kg *= 1e6;
  p.b_Ns_per_m *= 1e3;
  const auto w = ImplausibleUnitWarnings(p, {Log(0.1, 20e-6)});
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[0].find("sample rate 10 Hz"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("--time-unit"), std::string::npos) << w[0];
  EXPECT_NE(w[1].find("natural frequency"), std::string::npos) << w[1];
  EXPECT_NE(w[1].find("0.0592 Hz"), std::string::npos) << w[1];
}

TEST(identify_Plausibility, DisplacementInMicrometresLabelledMetresIsNamed) {
  StageParams p;
  p.d_m_per_V *= 1e6;
  const auto w = ImplausibleUnitWarnings(p, {Log(1e-4, 20.0)});
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[0].find("peak displacement 20 m"), std::string::npos) << w[0];
  EXPECT_NE(w[1].find("--output-unit"), std::string::npos) << w[1];
}

}  // namespace
}  // namespace pzt::identify
