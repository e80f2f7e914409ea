#include "pzt/identify/plausibility.hpp"

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/models/bouc_wen_oscillator.hpp"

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

TEST(identify_Plausibility, AnInputOfTheOtherQuantityIsRefused) {
  StageLog force = Log(1e-3, 1e-3);
  force.input_unit = "N";
  force.input_label = "column 2 (u_N)";
  EXPECT_NO_THROW(CheckInputUnits(*FindModel("bouc-wen-oscillator"), {force}));
  try {
    CheckInputUnits(*FindModel("piezo-stage"), {force});
    FAIL() << "a force log for the piezo stage";
  } catch (const InputError& e) {
    const std::string message = e.what();
    for (const char* part :
         {"log.csv", "column 2 (u_N) is a force [N]", "a voltage [V]", "--model"})
      EXPECT_NE(message.find(part), std::string::npos) << message;
  }
  StageLog undeclared = force;
  undeclared.input_unit = "";
  EXPECT_NO_THROW(CheckInputUnits(*FindModel("piezo-stage"), {undeclared}));
}

// The benchmark's oscillator at 750 Hz with a 1.5 mm stroke, then the same log with its time in
// ms and its displacement in um, both labelled in SI.
TEST(identify_Plausibility, TheOscillatorsRulesNameTheRateAndTheStroke) {
  const ModelPtr oscillator = FindModel("bouc-wen-oscillator");
  const OscillatorParams p;
  const std::vector<double> values = {p.m_kg,          p.c_Ns_per_m,       p.k_N_per_m,
                                      p.alpha_N_per_m, p.beta_gamma_per_m, p.beta_delta_per_m};
  EXPECT_TRUE(ImplausibleUnitWarnings(*oscillator, values, {Log(1 / 750.0, 1.5e-3)}).empty());
  const auto w = ImplausibleUnitWarnings(*oscillator, values, {Log(1 / 0.75, 1.5e3)});
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[0].find("sample rate 0.75 Hz"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("Bouc-Wen oscillator"), std::string::npos) << w[0];
  EXPECT_NE(w[1].find("peak displacement 1.5e+03 m"), std::string::npos) << w[1];
  EXPECT_NE(w[1].find("--output-unit"), std::string::npos) << w[1];
}

}  // namespace
}  // namespace pzt::identify
