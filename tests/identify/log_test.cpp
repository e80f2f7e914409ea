// Reading logs: units, columns, and every bad input as an InputError naming file and line.

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/identify/parameter_spec.hpp"
#include "pzt/identify/stage_log.hpp"

namespace pzt::identify {
namespace {

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/pzt_identify_" + name;
  std::ofstream(path) << text;
  return path;
}

std::string Rows(int n, double dt = 1e-3) {
  std::string out;
  for (int i = 0; i < n; ++i)
    out += std::to_string(i * dt) + "," + std::to_string(i * 0.5) + "," + std::to_string(i * 2.0) +
           "\n";
  return out;
}

// The InputError of reading `text`, which must name the file and contain `line` and `needle`.
void ExpectInputError(const std::string& name, const std::string& text, const std::string& where,
                      const std::string& needle, const LogReadOptions& options = {}) {
  const std::string path = WriteFile(name, text);
  try {
    ReadStageLog(path, options);
    FAIL() << "expected an InputError for " << name;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path + where), std::string::npos) << message;
    EXPECT_NE(message.find(needle), std::string::npos) << message;
  }
}

TEST(identify_ReadStageLog, UnitsComeFromHeaderSuffixes) {
  const std::string path = WriteFile(
      "units.csv", "# a comment\nt_ms;voltage_V;displacement_um\n" + [] {
        std::string s;
        for (int i = 0; i < 30; ++i)
          s += std::to_string(i) + ";" + std::to_string(i) + ";" + std::to_string(3 * i) + "\n";
        return s;
      }());
  const StageLog log = ReadStageLog(path);
  ASSERT_EQ(log.size(), 30u);
  EXPECT_DOUBLE_EQ(log.t_s[2], 2e-3);
  EXPECT_DOUBLE_EQ(log.u_V[2], 2.0);
  EXPECT_DOUBLE_EQ(log.y_m[2], 6e-6);
  EXPECT_EQ(log.line[0], 3);
}

TEST(identify_ReadStageLog, ForceColumnsAreReadAsForcesAndSaySo) {
  const StageLog log = ReadStageLog(WriteFile("force.csv", "t_s,u_kN,y_mm\n" + Rows(30)));
  EXPECT_DOUBLE_EQ(log.u_V[2], 1e3);  // 1 kN
  EXPECT_DOUBLE_EQ(log.y_m[2], 4e-3);
  EXPECT_EQ(log.input_unit, "N");
  EXPECT_EQ(log.input_label, "column 2 (u_kN)");
  EXPECT_EQ(ReadStageLog(WriteFile("millivolts.csv", "t_s,u_mV,y_m\n" + Rows(30))).input_unit, "V");
  EXPECT_EQ(ReadStageLog(WriteFile("bare.csv", "t,u,y\n" + Rows(30))).input_unit, "");
  LogReadOptions newtons;
  newtons.input_unit = "N";
  EXPECT_EQ(ReadStageLog(WriteFile("bare.csv", "t,u,y\n" + Rows(30)), newtons).input_unit, "N");
}

TEST(identify_ReadStageLog, NoHeaderNeedsColumnsRateAndUnits) {
  std::string text;
  for (int i = 0; i < 25; ++i)
    text += std::to_string(0.1 * i) + " 0 0 0 " + std::to_string(i) + "\n";
  const std::string path = WriteFile("instrument.dat", text);
  LogReadOptions o;
  o.input_column = "1";
  o.output_column = "5";
  o.output_unit = "um";
  o.rate_Hz = 200;
  const StageLog log = ReadStageLog(path, o);
  EXPECT_DOUBLE_EQ(log.t_s[4], 4 / 200.0);
  EXPECT_DOUBLE_EQ(log.y_m[4], 4e-6);
  EXPECT_DOUBLE_EQ(log.u_V[4], 0.4);
  // Without --rate the time column is missing.
  o.rate_Hz = 0;
  EXPECT_THROW(ReadStageLog(path, o), InputError);
}

TEST(identify_ReadStageLog, BadInputsNameFileLineAndColumn) {
  const std::string header = "t_s,voltage_V,displacement_m\n";
  ExpectInputError("missing.csv", "t_s,voltage_V,force_N\n" + Rows(30), "", "--output-col");
  ExpectInputError("text.csv", header + Rows(5) + "0.005,abc,1\n" + Rows(30), ":7",
                   "'abc' is not a number");
  ExpectInputError("nan.csv", header + Rows(3) + "0.004,nan,1\n" + Rows(30), ":5", "NaN");
  ExpectInputError("time.csv", header + "0,0,0\n0.001,1,1\n0.001,2,2\n" + Rows(30), ":4",
                   "time does not increase");
  ExpectInputError("short.csv", header + Rows(5), ":6", "needs at least 20");
  ExpectInputError("empty.csv", "", "", "no data rows");
  LogReadOptions o;
  o.output_column = "9";
  ExpectInputError("index.csv", header + Rows(30), "", "out of range", o);
}

TEST(identify_ParameterSpec, DefaultFixesKAndSaysSo) {
  const ParameterSpec spec;
  EXPECT_FALSE(spec.physical[2].free);
  EXPECT_NE(spec.IdentifiabilityNote().find("k is fixed at 300000"), std::string::npos);
  EXPECT_NO_THROW(spec.Validate());
}

TEST(identify_ParameterSpec, InvalidSettingsNameTheConstraint) {
  ParameterSpec spec;
  spec.SetBounds("d", 2e-6, 1e-6);
  EXPECT_THROW(spec.Validate(), InvalidArgument);
  ParameterSpec negative;
  negative.Fix("alpha", -1);
  EXPECT_THROW(negative.Validate(), InvalidArgument);
  ParameterSpec outside;
  outside.SetStart("d", 5e-6);
  outside.SetBounds("d", 1e-7, 1e-6);
  try {
    outside.Validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("ParameterSpec::d.value"), std::string::npos);
  }
  EXPECT_THROW(ParameterSpec{}.Free("zeta"), InvalidArgument);
  EXPECT_THROW(ApplyAssignment("d=abc", "--fix", &spec), InvalidArgument);
  // The whole value or an error naming the option: no numeric prefix, no overflow to inf.
  for (const char* bad : {"d=1e-6x", "d=1e400", "d= 1e-6", "d=nan"}) {
    try {
      ApplyAssignment(bad, "--start", &spec);
      ADD_FAILURE() << bad;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--start d: '", 0), 0u) << e.what();
    }
  }
  ApplyAssignment("d=1e-320", "--start", &spec);  // subnormal, still a number
  EXPECT_EQ(spec.Setting("d").value, 1e-320);
}

TEST(identify_ParameterSpec, JsonSpecAndAssignments) {
  ParameterSpec spec;
  ApplySpecJson(nlohmann::json::parse(R"({"free": ["delay"], "fix": {"gamma": 0.03},
                                           "bounds": {"d": [1e-7, null]}, "start": {"b": 4000}})"),
                "spec.json", &spec);
  EXPECT_TRUE(spec.Setting("delay").free);
  EXPECT_FALSE(spec.Setting("gamma").free);
  EXPECT_DOUBLE_EQ(spec.Setting("gamma").value, 0.03);
  EXPECT_DOUBLE_EQ(spec.Setting("d").lower, 1e-7);
  EXPECT_TRUE(std::isinf(spec.Setting("d").upper));
  EXPECT_DOUBLE_EQ(spec.Setting("b").value, 4000);
  ApplyAssignment("beta=0.01:0.1", "--bounds", &spec);
  EXPECT_DOUBLE_EQ(spec.Setting("beta").upper, 0.1);
  try {
    ApplySpecJson(nlohmann::json::parse(R"({"fix": {"q": 1}})"), "spec.json", &spec);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("spec.json: field 'fix.q'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace pzt::identify
