// Every export format reads back to the same gains; the C header compiles as C99 and C++17 and
// computes what DiscreteController computes.

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/export/controller_export.hpp"
#include "pzt/io/table.hpp"
#include "support/c_consumer.hpp"
#include "support/scratch_dir.hpp"

namespace pzt {
namespace {

namespace fs = std::filesystem;

class export_ExportTest : public test_support::ScratchDirTest {
 protected:
  ExportSpec Spec(LengthUnit unit, ControllerOptions c = {}) const {
    ExportSpec s;
    DiscretizationOptions o;
    o.sample_time_s = 5e-5;
    c.u_min_V = -30;
    c.u_max_V = 150;
    s.design = DesignDiscreteController(c, {62.61, 80.0102, 0.0301}, StageParams{}, o);
    s.unit = unit;
    s.source = "gains.json";
    return s;
  }
};

TEST_F(export_ExportTest, EveryFormatReadsBackToTheSameGains) {
  for (LengthUnit unit :
       {LengthUnit::kMetre, LengthUnit::kMicrometre, LengthUnit::kMillimetre, LengthUnit::kInch}) {
    const ExportSpec spec = Spec(unit);
    for (const std::string& f : ExportFormatNameList()) {
      const std::string path = Path("ctl." + f);
      WriteFileAtomically(path, RenderExport(f, spec));
      const ReadBack r = ReadExportFile(path);
      EXPECT_EQ(r.format, f);
      EXPECT_NEAR(r.gains_V.kp, 62.61, 1e-12 * 62.61) << f;
      EXPECT_NEAR(r.gains_V.ki, 80.0102, 1e-12 * 80.0102) << f;
      EXPECT_NEAR(r.gains_V.kd, 0.0301, 1e-12 * 0.0301) << f;
      EXPECT_EQ(r.d_m_per_V, 9.013e-7) << f;
      EXPECT_EQ(r.sample_time_s, 5e-5) << f;
    }
  }
}

TEST_F(export_ExportTest, GainsAreConvertedToTheControllersUnit) {
  const ExportSpec spec = Spec(LengthUnit::kMicrometre);
  const std::string ros2 = RenderExport("ros2", spec);
  // Kp per um = Kp / (d 1e6) = 62.61 / 0.9013.
  const size_t p = ros2.find("        p: ");
  ASSERT_NE(p, std::string::npos) << ros2;
  EXPECT_EQ(std::strtod(ros2.c_str() + p + 11, nullptr), 62.61 / (9.013e-7 * 1e6)) << ros2;
  // The default reference range is the limits' [0, 150] V: the feedforward takes it all.
  for (const char* field : {"i_clamp_max", "i_clamp_min", "u_clamp_max: 0.0", "u_clamp_min: -30.0",
                            "antiwindup_strategy", "dof_names: [stage_x]"})
    EXPECT_NE(ros2.find(field), std::string::npos) << field;
  const std::string ini = RenderExport("linuxcnc", spec);
  for (const char* field : {"\nP = ", "\nI = ", "\nD = ", "\nFF0 = ", "\nFF1 = ", "\nBIAS = -60\n",
                            "\nDEADBAND = ", "\nMAX_OUTPUT = 90\n", "\nOFFSET = 60\n",
                            "setp pzt-offset.offset [PZT_PID]OFFSET"})
    EXPECT_NE(ini.find(field), std::string::npos) << field;
  const std::string m = RenderExport("matlab", spec);
  for (const char* field : {"'IFormula', 'Trapezoidal', 'DFormula', 'BackwardEuler'",
                            "C = C_pi + C_d;", "pkg load control", "Phi = [", "L = ["})
    EXPECT_NE(m.find(field), std::string::npos) << field;
}

TEST_F(export_ExportTest, BadFilesAreRejectedWithTheField) {
  std::ofstream(Path("g.json")) << R"({"Kp": 1, "Ki": 2})";
  try {
    ReadGainsFile(Path("g.json"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("Kd"), std::string::npos) << e.what();
  }
  std::ofstream(Path("o.json")) << R"({"Kp": 1, "Ki": 2, "Kd": 0, "model": "bouc-wen-oscillator"})";
  EXPECT_THROW(ReadGainsFile(Path("o.json")), InputError);
  std::ofstream(Path("t.json")) << R"({"Kp": "fast", "Ki": 2, "Kd": 0})";
  EXPECT_THROW(ReadGainsFile(Path("t.json")), InputError);
  std::ofstream(Path("x.txt")) << "hello\n";
  EXPECT_THROW(ReadExportFile(Path("x.txt")), InputError);
  WriteFileAtomically(Path("c.ros2"), RenderExport("ros2", Spec(LengthUnit::kMetre)));
  std::string text;
  {
    std::ifstream in(Path("c.ros2"));
    std::stringstream b;
    b << in.rdbuf();
    text = b.str();
  }
  const size_t p = text.find("        p: ");
  text.replace(p, 11, "        p: abc #");
  std::ofstream(Path("c.ros2")) << text;
  EXPECT_THROW(ReadExportFile(Path("c.ros2")), InputError);
}

TEST_F(export_ExportTest, CHeaderCompilesAndMatchesTheLibrary) {
  for (const auto& drive : {ObserverDrive::kReference, ObserverDrive::kAppliedVoltage}) {
    ControllerOptions c;
    c.observer_drive = drive;
    const ExportSpec spec = Spec(LengthUnit::kMicrometre, c);
    WriteFileAtomically(Path("pzt_controller.h"), RenderExport("c-header", spec));
    // A scripted run: a triangle setpoint and a lagging, slightly noisy measurement.
    const int n = 400;
    test_support::WriteStepLoopMain(dir_, n, "k * PZT_TS_S",
                                    "72.0 * (t < 0.01 ? t / 0.01 : 2.0 - t / 0.01)",
                                    "0.9 * r + 0.3 * ((k * 7919) % 13 - 6) / 6.0");
    const std::vector<std::string> outputs = test_support::CompileAndRunAsC99AndCxx17(dir_);
    ASSERT_EQ(outputs.size(), 2u) << "gcc -std=c99 / g++ -std=c++17 failed on the header";
    for (const std::string& output : outputs) {
      std::ifstream out(output);
      DiscreteController reference(spec.design);
      const double f = 1e6 * 9.013e-7;  // um per V of error
      for (int k = 0; k < n; ++k) {
        double u_c;
        ASSERT_TRUE(out >> u_c) << output << " sample " << k;
        const double t = k * 5e-5;
        const double r = 72.0 * (t < 0.01 ? t / 0.01 : 2.0 - t / 0.01);
        const double y = 0.9 * r + 0.3 * ((k * 7919) % 13 - 6) / 6.0;
        const double u = reference.Step(r / f, y * 1e-6);
        ASSERT_NEAR(u_c, u, 1e-9 * (std::abs(u) + 1.0)) << output << " sample " << k;
      }
    }
  }
}

}  // namespace
}  // namespace pzt
