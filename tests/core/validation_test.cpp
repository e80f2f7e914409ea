// Invalid inputs raise the documented errors, naming what is wrong.

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/core/simulation.hpp"
#include "pzt/io/json_io.hpp"

namespace pzt {
namespace {

template <class F>
std::string MessageOf(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(core_Validation, StageParametersNameTheValue) {
  for (const char* name : {"m", "k", "d", "alpha"}) {
    StageParams p;
    SetStageParameter(p, name, -1.0);
    const std::string msg = MessageOf([&] { Validate(p); });
    EXPECT_NE(msg.find(std::string("StageParams::") + name + " = -1"), std::string::npos) << msg;
    EXPECT_NE(msg.find("Violated constraint"), std::string::npos) << msg;
  }
  StageParams p;
  p.k_N_per_m = 0.0;
  EXPECT_THROW(Validate(p), InvalidArgument);
  p = StageParams{};
  p.n = 0.5;
  EXPECT_THROW(Validate(p), InvalidArgument);
  EXPECT_THROW(GetStageParameter(p, "mass"), InvalidArgument);
}

TEST(core_Validation, ControllerOptions) {
  ControllerOptions c;
  c.u_min_V = 10;
  c.u_max_V = 0;
  EXPECT_NE(MessageOf([&] { c.Validate(); }).find("u_min_V"), std::string::npos);
  c = ControllerOptions{};
  c.observer_poles_rad_per_s = {-10, 5, -12};
  EXPECT_NE(MessageOf([&] { c.Validate(); }).find("observer_poles"), std::string::npos);
  c = ControllerOptions{};
  c.derivative_filter_s = -1;
  EXPECT_THROW(c.Validate(), InvalidArgument);
  EXPECT_THROW(ParseLoopMode("closed"), InvalidArgument);
}

TEST(core_Validation, SimulationAndIntegratorOptions) {
  SimulationOptions s;
  s.t_end_s = 0;
  EXPECT_NE(MessageOf([&] { s.Validate(); }).find("t_end_s"), std::string::npos);
  s = SimulationOptions{};
  s.integrator.relative_tolerance = -1;
  EXPECT_NE(MessageOf([&] { s.Validate(); }).find("relative_tolerance"), std::string::npos);
  s = SimulationOptions{};
  s.integrator.max_steps = 0;
  EXPECT_THROW(s.Validate(), InvalidArgument);
}

TEST(core_Validation, LoopSpecNeedsAReference) {
  LoopSpec<double> spec;
  EXPECT_THROW(PrepareLoopSpec(spec), InvalidArgument);
}

TEST(core_JsonIo, StageRoundTripsAndRejectsUnknownKeys) {
  StageParams p;
  p.m_kg = 3.0;
  EXPECT_EQ(StageFromJson(StageToJson(p), "x.json").m_kg, 3.0);
  const nlohmann::json fit = {{"model", "piezo-stage"}, {"parameters", {{"d", 1e-6}}}};
  EXPECT_EQ(StageFromJson(fit, "fit.json").d_m_per_V, 1e-6);
  const std::string msg = MessageOf([] { StageFromJson({{"mass", 2.0}}, "p.json"); });
  EXPECT_NE(msg.find("p.json"), std::string::npos);
  EXPECT_NE(msg.find("mass"), std::string::npos);
  EXPECT_THROW(StageFromJson({{"m", "heavy"}}, "p.json"), InputError);
  EXPECT_THROW(StageFromJson({{"m", -2.0}}, "p.json"), InputError);
  EXPECT_THROW(StageFromJson({{"model", "oscillator"}}, "p.json"), InputError);
  EXPECT_THROW(GainsFromJson({{"Kp", 1.0}}, "g.json"), InputError);
  // A string of invalid UTF-8 (read from a damaged YAML file; fuzz_check_readers found it)
  // is an InputError that shows it, not an exception from the JSON library's dump.
  try {
    GainsFromJson({{"Kp", std::string("\xff\xfe")}, {"Ki", 1.0}, {"Kd", 0.0}}, "g.yaml");
    ADD_FAILURE() << "a string was read as a gain";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected a number"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pzt
