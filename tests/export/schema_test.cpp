// The ros2 file against pid_controller's parameter schema, per distribution, as encoded from
// ros2_controllers' pid_controller/src/pid_controller.yaml on the humble, jazzy and kilted
// branches; and every YAML export read with a strict typed read.

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "pzt/export/controller_export.hpp"

namespace pzt {
namespace {

enum class Type { kDouble, kBool, kString, kStringArray };
using Schema = std::map<std::string, Type>;

struct DistroSchema {
  Schema top, gains;
  std::set<std::string> antiwindup_strategies;  // one_of; empty: no such parameter
};

DistroSchema SchemaOf(RosDistro distro) {
  const Type D = Type::kDouble, B = Type::kBool, S = Type::kString, A = Type::kStringArray;
  DistroSchema s;
  s.top = {{"dof_names", A},
           {"reference_and_state_dof_names", A},
           {"command_interface", S},
           {"reference_and_state_interfaces", A},
           {"use_external_measured_states", B}};
  s.gains = {{"p", D},
             {"i", D},
             {"d", D},
             {"i_clamp_max", D},
             {"i_clamp_min", D},
             {"feedforward_gain", D},
             {"angle_wraparound", B}};
  if (distro == RosDistro::kHumble) {
    s.gains["antiwindup"] = B;
    return s;
  }
  s.top["set_current_state_as_first_setpoint"] = B;
  for (const auto& [k, t] : Schema{{"u_clamp_max", D},
                                   {"u_clamp_min", D},
                                   {"antiwindup_strategy", S},
                                   {"tracking_time_constant", D},
                                   {"error_deadband", D},
                                   {"save_i_term", B},
                                   {"activate_state_publisher", B}})
    s.gains[k] = t;
  if (distro == RosDistro::kJazzy) {
    s.top["enable_feedforward"] = B;
    s.gains["antiwindup"] = B;
    s.antiwindup_strategies = {"back_calculation", "conditional_integration", "legacy", "none"};
  } else {
    s.antiwindup_strategies = {"back_calculation", "conditional_integration", "none"};
  }
  return s;
}

// YAML 1.2 core schema (what rcl_yaml_param_parser types by): a float has '.', an exponent or
// is .inf / .nan; an integer has neither.
bool IsYamlFloat(const YAML::Node& n) {
  static const std::regex real(
      "[-+]?(\\.[0-9]+|[0-9]+\\.[0-9]*|[0-9]+(\\.[0-9]*)?[eE][-+]?[0-9]+)|[-+]?\\.inf|\\.nan");
  return n.IsScalar() && n.Tag() == "?" && std::regex_match(n.Scalar(), real);
}
bool IsYamlInteger(const YAML::Node& n) {
  return n.IsScalar() && n.Tag() == "?" && std::regex_match(n.Scalar(), std::regex("[-+]?[0-9]+"));
}

void ExpectType(const YAML::Node& n, Type t, const std::string& where) {
  switch (t) {
    case Type::kDouble:
      EXPECT_TRUE(IsYamlFloat(n)) << where << " = '" << n.Scalar() << "' is not a YAML float";
      break;
    case Type::kBool:
      EXPECT_TRUE(n.IsScalar() && (n.Scalar() == "true" || n.Scalar() == "false")) << where;
      break;
    case Type::kString:
      EXPECT_TRUE(n.IsScalar()) << where;
      break;
    case Type::kStringArray:
      EXPECT_TRUE(n.IsSequence()) << where;
      for (const auto& e : n) EXPECT_TRUE(e.IsScalar() && !IsYamlFloat(e)) << where;
      break;
  }
}

ExportSpec Spec(LoopMode mode, double u_min, double u_max) {
  ControllerOptions c;
  c.mode = mode;
  c.u_min_V = u_min;
  c.u_max_V = u_max;
  DiscretizationOptions o;
  o.sample_time_s = 1e-4;
  ExportSpec s;
  // Round values on purpose: 150 must still be written as a float.
  s.design = DesignDiscreteController(c, {100.0, 50.0, 0.0}, StageParams{}, o);
  s.reference_min_V = 0;
  s.reference_max_V = 80;
  return s;
}

TEST(export_Ros2Schema, EveryFieldExistsEveryDoubleIsAFloatRequiredFieldsPresent) {
  const double inf = std::numeric_limits<double>::infinity();
  for (RosDistro distro : {RosDistro::kHumble, RosDistro::kJazzy, RosDistro::kKilted}) {
    for (const auto& [lo, hi] : {std::pair{-30.0, 150.0}, std::pair{-inf, inf}}) {
      ExportSpec spec = Spec(LoopMode::kHybrid, lo, hi);
      spec.ros_distro = distro;
      const std::string name = RosDistroName(distro) + (std::isinf(lo) ? " unlimited" : "");
      const YAML::Node doc = YAML::Load(RenderExport("ros2", spec));
      const DistroSchema schema = SchemaOf(distro);
      // controller_manager: update_rate is an integer [Hz]; the controller's type.
      const YAML::Node cm = doc["controller_manager"]["ros__parameters"];
      EXPECT_TRUE(IsYamlInteger(cm["update_rate"])) << name;
      EXPECT_EQ(cm["update_rate"].as<int>(), 10000) << name;
      EXPECT_EQ(cm["pid_controller"]["type"].as<std::string>(), "pid_controller/PidController");
      const YAML::Node params = doc["pid_controller"]["ros__parameters"];
      ASSERT_TRUE(params.IsMap()) << name;
      for (const char* required :
           {"dof_names", "command_interface", "reference_and_state_interfaces"}) {
        ASSERT_TRUE(params[required]) << name << ": " << required << " missing";
        EXPECT_TRUE(params[required].IsSequence() ? params[required].size() > 0
                                                  : !params[required].Scalar().empty())
            << name << ": " << required << " empty";
      }
      EXPECT_LT(params["reference_and_state_interfaces"].size(), 3u);
      for (const auto& kv : params) {
        const std::string key = kv.first.as<std::string>();
        if (key == "gains") continue;
        ASSERT_TRUE(schema.top.count(key)) << name << ": no parameter '" << key << "'";
        ExpectType(kv.second, schema.top.at(key), name + " " + key);
      }
      const std::string dof = params["dof_names"][0].as<std::string>();
      const YAML::Node gains = params["gains"][dof];
      ASSERT_TRUE(gains.IsMap()) << name;
      for (const auto& kv : gains) {
        const std::string key = kv.first.as<std::string>();
        ASSERT_TRUE(schema.gains.count(key)) << name << ": no gains parameter '" << key << "'";
        ExpectType(kv.second, schema.gains.at(key), name + " gains." + key);
      }
      // Humble's i clamps default to 0 (no integral): always written.
      EXPECT_TRUE(gains["i_clamp_max"] && gains["i_clamp_min"]) << name;
      if (!schema.antiwindup_strategies.empty()) {
        EXPECT_TRUE(schema.antiwindup_strategies.count(gains["antiwindup_strategy"].Scalar()))
            << name;
        EXPECT_EQ(gains["u_clamp_max"].Scalar(), std::isinf(hi) ? ".inf" : "70.0") << name;
        EXPECT_EQ(gains["u_clamp_min"].Scalar(), std::isinf(lo) ? "-.inf" : "-30.0") << name;
      }
      // jazzy only applies the feedforward with enable_feedforward.
      if (distro == RosDistro::kJazzy) {
        EXPECT_EQ(params["enable_feedforward"].Scalar(), "true");
      }
    }
  }
}

// What control_toolbox checks when pid_controller configures its Pid from the gains, per
// distribution, transcribed from the upstream sources and checked against them line by line:
// humble: control_toolbox src/pid.cpp Pid::setGains (i_min > i_max is refused, the gains
// skipped); jazzy (control_toolbox 05de3c6) and kilted (f78ba58): Pid::Gains::validate
// (u_min < u_max, neither NaN) and AntiWindupStrategy::validate (i_min <= 0 <= i_max,
// back_calculation with a finite tracking_time_constant >= 0), and ros2_controllers'
// pid_controller.yaml one_of list of antiwindup_strategy (kilted has no "legacy"). The files
// themselves are not vendored: the project commits no fetched upstream code. A gains set
// failing one of these makes on_configure fail (jazzy, kilted) or leaves the defaults
// (humble).
std::vector<std::string> ConfigureProblems(RosDistro distro, const YAML::Node& g) {
  std::vector<std::string> problems;
  const double i_min = g["i_clamp_min"].as<double>(), i_max = g["i_clamp_max"].as<double>();
  if (i_min > i_max) problems.push_back("i_min > i_max");
  if (distro == RosDistro::kHumble) return problems;
  const double u_min = g["u_clamp_min"].as<double>(), u_max = g["u_clamp_max"].as<double>();
  if (std::isnan(u_min) || std::isnan(u_max)) problems.push_back("u_min or u_max is NaN");
  if (!(u_min < u_max)) problems.push_back("u_min >= u_max (Gains::validate needs u_min < u_max)");
  if (i_min > 0) problems.push_back("i_min > 0 (AntiWindupStrategy needs i_min <= 0)");
  if (i_max < 0) problems.push_back("i_max < 0 (AntiWindupStrategy needs i_max >= 0)");
  const std::string strategy = g["antiwindup_strategy"].as<std::string>();
  std::vector<std::string> strategies = {"back_calculation", "conditional_integration", "none"};
  if (distro == RosDistro::kJazzy) strategies.push_back("legacy");
  if (std::find(strategies.begin(), strategies.end(), strategy) == strategies.end())
    problems.push_back("antiwindup_strategy '" + strategy + "' is not one of the distro's");
  const double tt = g["tracking_time_constant"].as<double>();
  if (strategy == "back_calculation" && !(std::isfinite(tt) && tt >= 0))
    problems.push_back("back_calculation needs a finite tracking_time_constant >= 0");
  return problems;
}

TEST(export_Ros2Schema, TheGainsPassControlToolboxsValidationForAnyLimitsAndReferenceRange) {
  // u_min above the reference's lowest voltage, or u_max below its highest, once put the
  // integral's room on one side of 0 (i_clamp_min > 0 or i_clamp_max < 0).
  struct Case {
    LoopMode mode;
    double u_min, u_max;
    AntiWindup aw;
  };
  for (const Case c : {Case{LoopMode::kPid, 10, 150, AntiWindup::kClamping},
                       Case{LoopMode::kHybrid, -30, 60, AntiWindup::kClamping},
                       Case{LoopMode::kPid, -150, -10, AntiWindup::kBackCalculation},
                       Case{LoopMode::kHybrid, -30, 150, AntiWindup::kNone},
                       Case{LoopMode::kHybrid, 5, 100, AntiWindup::kBackCalculation}}) {
    for (RosDistro distro : {RosDistro::kHumble, RosDistro::kJazzy, RosDistro::kKilted}) {
      ExportSpec spec = Spec(c.mode, c.u_min, c.u_max);
      spec.design.controller.anti_windup = c.aw;
      spec.ros_distro = distro;
      const std::string name = RosDistroName(distro) + " " + LoopModeName(c.mode) + " " +
                               std::to_string(c.u_min) + ":" + std::to_string(c.u_max);
      const YAML::Node doc = YAML::Load(RenderExport("ros2", spec));
      const YAML::Node g = doc["pid_controller"]["ros__parameters"]["gains"]["stage_x"];
      for (const std::string& problem : ConfigureProblems(distro, g))
        ADD_FAILURE() << name << ": " << problem;
    }
  }
}

// Every scalar of the yaml export keeps the type it has in the json export.
void ExpectSameTypes(const YAML::Node& y, const nlohmann::json& j, const std::string& where) {
  if (j.is_object()) {
    ASSERT_TRUE(y.IsMap()) << where;
    for (auto it = j.begin(); it != j.end(); ++it)
      ExpectSameTypes(y[it.key()], it.value(), where + "." + it.key());
  } else if (j.is_array()) {
    ASSERT_TRUE(y.IsSequence()) << where;
    ASSERT_EQ(y.size(), j.size()) << where;
    for (size_t i = 0; i < j.size(); ++i) ExpectSameTypes(y[i], j[i], where);
  } else if (j.is_number_float()) {
    EXPECT_TRUE(IsYamlFloat(y)) << where << " = '" << y.Scalar() << "'";
    EXPECT_EQ(y.as<double>(), j.get<double>()) << where;
  } else if (j.is_number_integer()) {
    EXPECT_TRUE(IsYamlInteger(y)) << where << " = '" << y.Scalar() << "'";
  } else if (j.is_boolean()) {
    EXPECT_EQ(y.as<bool>(), j.get<bool>()) << where;
  } else if (j.is_null()) {
    EXPECT_TRUE(y.IsNull()) << where;
  } else {
    EXPECT_EQ(y.Tag(), "!") << where << ": a string must be quoted";
    EXPECT_EQ(y.as<std::string>(), j.get<std::string>()) << where;
  }
}

TEST(export_YamlExport, TypesAreStableUnderAStrictTypedRead) {
  const ExportSpec spec = Spec(LoopMode::kHybrid, -30, 150);
  const YAML::Node y = YAML::Load(RenderExport("yaml", spec));
  ExpectSameTypes(y, ExportDocument(spec), "");
  EXPECT_EQ(y["limits"]["u_max_V"].Scalar(), "150.0");
}

}  // namespace
}  // namespace pzt
