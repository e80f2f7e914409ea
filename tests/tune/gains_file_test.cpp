// gains.json: written and read by one library, nothing tuned lost, old files still read.

#include <gtest/gtest.h>

#include <limits>

#include "pzt/core/errors.hpp"
#include "pzt/tune/gains_file.hpp"

namespace pzt {
namespace {

using nlohmann::json;

GainsFile Tuned() {
  GainsFile g;
  g.gains = {12.5, 300.0, 0.0993};
  g.controller.u_min_V = -30;
  g.controller.u_max_V = 150;
  g.controller.anti_windup = AntiWindup::kBackCalculation;
  g.controller.tracking_time_s = 2e-3;
  g.controller.observer_drive = ObserverDrive::kAppliedVoltage;
  g.controller.observer_poles_rad_per_s = {-20, -21, -22};
  g.controller.derivative_filter_s = 1e-4;
  g.has_plant = g.has_observer_model = true;
  g.plant.k_N_per_m = 2e5;
  g.observer_model.alpha = 0.5;
  g.target = {{"format", "ros2"}, {"sample_time_s", 1e-4}};
  g.tuning = {{"cost", 0.25}, {"tuner", "pso"}, {"Kp", 99.0}};  // a stale Kp is not the gain
  return g;
}

TEST(tune_GainsFile, EveryControllerOptionSurvivesTheRoundTrip) {
  const json j = GainsFileToJson(Tuned());
  EXPECT_EQ(j["format"], "pzt-gains");
  EXPECT_EQ(j["version"], kGainsFileVersion);
  EXPECT_EQ(j["model"], "piezo-stage");
  EXPECT_EQ(j["Kp"], 12.5);
  const GainsFile r = GainsFileFromJson(j, "gains.json");
  EXPECT_TRUE(r.missing.empty());
  EXPECT_EQ(r.gains.kd, 0.0993);
  EXPECT_EQ(r.controller.u_min_V, -30);
  EXPECT_EQ(r.controller.u_max_V, 150);
  EXPECT_EQ(r.controller.anti_windup, AntiWindup::kBackCalculation);
  EXPECT_EQ(r.controller.tracking_time_s, 2e-3);
  EXPECT_EQ(r.controller.observer_drive, ObserverDrive::kAppliedVoltage);
  EXPECT_EQ(r.controller.observer_poles_rad_per_s[2], -22);
  EXPECT_EQ(r.controller.derivative_filter_s, 1e-4);
  EXPECT_EQ(r.plant.k_N_per_m, 2e5);
  EXPECT_EQ(r.observer_model.alpha, 0.5);
  EXPECT_EQ(r.target["format"], "ros2");
  EXPECT_EQ(r.tuning["tuner"], "pso");
  EXPECT_FALSE(r.tuning.contains("Kp"));
}

TEST(tune_GainsFile, NoLimitIsNullAndReadsBackAsInfinite) {
  GainsFile g = Tuned();
  g.controller.u_min_V = -std::numeric_limits<double>::infinity();
  const json j = GainsFileToJson(g);
  EXPECT_TRUE(j["controller"]["u_min_V"].is_null());
  EXPECT_EQ(GainsFileFromJson(j, "g.json").controller.u_min_V,
            -std::numeric_limits<double>::infinity());
}

TEST(tune_GainsFile, VersionOneFilesReadAndSayWhatTheyLack) {
  // Version 1: no format, the observer's parameters under "model".
  const json v1 = {{"Kp", 1.0}, {"Ki", 2.0}, {"Kd", 0.0}, {"model", {{"alpha", 0.7}}}};
  const GainsFile r = GainsFileFromJson(v1, "old.json");
  EXPECT_EQ(r.version, 1);
  EXPECT_TRUE(r.has_observer_model);
  EXPECT_EQ(r.observer_model.alpha, 0.7);
  ASSERT_EQ(r.missing.size(), 1u);
  EXPECT_EQ(r.missing[0], "controller");
  EXPECT_EQ(r.initial_state, "first-command");
}

std::string ErrorOf(const json& j) {
  try {
    GainsFileFromJson(j, "bad.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(tune_GainsFile, BadFieldsAreNamed) {
  json j = GainsFileToJson(Tuned());
  j["controller"]["u_max"] = 3;
  EXPECT_NE(ErrorOf(j).find("controller.u_max"), std::string::npos) << ErrorOf(j);
  j = GainsFileToJson(Tuned());
  j["controller"]["anti_windup"] = "sometimes";
  EXPECT_NE(ErrorOf(j).find("controller.anti_windup"), std::string::npos) << ErrorOf(j);
  j = GainsFileToJson(Tuned());
  j["version"] = kGainsFileVersion + 1;
  EXPECT_NE(ErrorOf(j).find("version"), std::string::npos) << ErrorOf(j);
  j = GainsFileToJson(Tuned());
  j["model"] = {{"alpha", 1.0}};  // version 2 keeps "model" a tag
  EXPECT_NE(ErrorOf(j).find("model"), std::string::npos) << ErrorOf(j);
  j = GainsFileToJson(Tuned());
  j["controller"]["u_min_V"] = 200;  // above u_max
  EXPECT_NE(ErrorOf(j).find("controller"), std::string::npos) << ErrorOf(j);
  j = GainsFileToJson(Tuned());
  j.erase("Kd");
  EXPECT_NE(ErrorOf(j).find("Kd"), std::string::npos) << ErrorOf(j);
}

}  // namespace
}  // namespace pzt
