// The exported files in the programs that read them: the MATLAB file in GNU Octave with the
// control package, the YAML files in PyYAML (a YAML 1.1 loader), against pzt's discrete
// controller (all installed by scripts/quickstart.sh).

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/core/sampled_data.hpp"
#include "pzt/export/controller_export.hpp"
#include "pzt/export/targets.hpp"
#include "pzt/export/verify.hpp"
#include "pzt/io/table.hpp"
#include "support/scratch_dir.hpp"

namespace pzt {
namespace {

namespace fs = std::filesystem;

using export_ConsumerTest = test_support::ScratchDirTest;

// The error sequence starts at zero (a stage at rest), where pzt's start rule and zero initial
// states agree; it then exercises every coefficient: a ramp, a step and a sine.
std::vector<double> ErrorSequence_V(int n) {
  std::vector<double> e(n);
  for (int k = 0; k < n; ++k)
    e[k] = k == 0 ? 0.0 : 0.5 * k / n + (k > n / 3 ? 2.0 : 0.0) + std::sin(0.37 * k);
  return e;
}

// The thesis gains under `controller` at Ts (Tf: NaN for the default), per micrometre.
ExportSpec ThesisSpec(const ControllerOptions& controller, double ts,
                      double tf_s = std::numeric_limits<double>::quiet_NaN()) {
  DiscretizationOptions disc;
  disc.sample_time_s = ts;
  disc.derivative_filter_s = tf_s;
  ExportSpec spec;
  spec.design = DesignDiscreteController(controller, {62.61, 80.0102, 0.0301}, StageParams{}, disc);
  spec.unit = LengthUnit::kMicrometre;
  spec.source = "gains.json";
  spec.reference_min_V = 0;
  spec.reference_max_V = 80;
  return spec;
}

ControllerOptions PidOnly() {
  ControllerOptions c;
  c.mode = LoopMode::kPid;
  return c;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// One value a line, times `scale`, to the last bit.
void WriteColumn(const std::string& path, const std::vector<double>& values, double scale) {
  std::ofstream out(path);
  char buf[40];
  for (double v : values) {
    std::snprintf(buf, sizeof buf, "%.17g\n", v * scale);
    out << buf;
  }
}

// Runs an Octave script in `dir`; its output goes to `log` there. Empty on success, else why.
std::string Octave(const fs::path& dir, const std::string& script, const std::string& log) {
  const std::string cmd = "cd '" + dir.string() + "' && octave --no-gui --no-window-system " +
                          "--quiet " + script + " > " + log + " 2>&1";
  return std::system(cmd.c_str()) == 0 ? "" : "octave failed: " + Slurp((dir / log).string());
}

// Writes `script` in dir as the exported controller.m sourced, then `body`, and runs it as
// Octave does: "" when it ran, else what Octave printed.
std::string OctaveWithController(const fs::path& dir, const std::string& script,
                                 const std::string& body, const std::string& log) {
  std::ofstream((dir / script).string()) << "source('controller.m');\n" << body;
  return Octave(dir, script, log);
}

TEST_F(export_ConsumerTest, MatlabFileRunsInOctaveAndMatchesPztsDiscreteController) {
  ASSERT_EQ(std::system("command -v octave >/dev/null 2>&1"), 0)
      << "GNU Octave is needed: apt-get install octave octave-control (scripts/quickstart.sh "
         "installs them)";
  const int n = 300;
  const std::vector<double> e_V = ErrorSequence_V(n);
  struct Case {
    LengthUnit unit;
    DerivativeOn derivative;
    DiscreteMethod integral;
  };
  for (const Case c :
       {Case{LengthUnit::kMicrometre, DerivativeOn::kError, DiscreteMethod::kTrapezoidal},
        Case{LengthUnit::kMetre, DerivativeOn::kMeasurement, DiscreteMethod::kForwardEuler}}) {
    ExportSpec spec;
    ControllerOptions controller;
    controller.mode = LoopMode::kPid;
    controller.derivative_on = c.derivative;
    DiscretizationOptions disc;
    disc.sample_time_s = 1e-4;
    disc.integral_method = c.integral;
    disc.derivative_filter_s = 3e-4;
    spec.design =
        DesignDiscreteController(controller, {62.61, 80.0102, 0.0301}, StageParams{}, disc);
    spec.unit = c.unit;
    spec.source = "gains.json";
    WriteFileAtomically(Path("controller.m"), RenderExport("matlab", spec));
    const double f = ErrorFactor(spec);
    WriteColumn(Path("e.txt"), e_V, f);
    // Derivative on the error: u = C e. On the measurement with u_ref = 0: e = -y, so
    // u = C_pi e - C_d y = (C_pi + C_d) e.
    ASSERT_EQ(OctaveWithController(
                  dir_, "run.m",
                  "e = load('e.txt'); t = (0:numel(e) - 1)' * Ts;\n"
                  "u = lsim(C_pi, e, t) + lsim(C_d, e, t);\n"
                  "fid = fopen('u.txt', 'w'); fprintf(fid, '%.17g\\n', u); fclose(fid);\n",
                  "octave.log"),
              "");
    std::ifstream out(Path("u.txt"));
    DiscreteController pzt(spec.design);
    std::vector<double> u_pzt, u_octave;
    for (int k = 0; k < n; ++k) {
      const double y_m = c.derivative == DerivativeOn::kError ? 0.0 : -e_V[k] * 9.013e-7;
      const double u_ref = c.derivative == DerivativeOn::kError ? e_V[k] : 0.0;
      u_pzt.push_back(pzt.Step(u_ref, y_m));
      double u;
      ASSERT_TRUE(out >> u) << "sample " << k;
      u_octave.push_back(u);
    }
    double scale = 0, worst = 0;
    for (int k = 0; k < n; ++k) {
      scale = std::max(scale, std::abs(u_pzt[k]));
      worst = std::max(worst, std::abs(u_octave[k] - u_pzt[k]));
    }
    EXPECT_GT(scale, 100.0);  // the sequence drives every term
    EXPECT_LE(worst, 1e-9 * scale) << "largest difference " << worst << " V of " << scale;
  }
}

// Debian's python3 (where python3-yaml and python3-scipy install).
std::string Python() {
  return std::system("test -x /usr/bin/python3") == 0 ? "/usr/bin/python3" : "python3";
}

TEST_F(export_ConsumerTest, YamlFilesKeepTheirTypesInPyYaml) {
  ASSERT_EQ(std::system((Python() + " -c 'import yaml' >/dev/null 2>&1").c_str()), 0)
      << "PyYAML is needed: apt-get install python3-yaml (scripts/quickstart.sh installs it)";
  const std::string script =
      std::string(PZT_SOURCE_DIR) + "/tests/export/consumers/yaml11_types.py";
  // Ts = 1e-5 once wrote 1e-05, a string to YAML 1.1 readers.
  for (double ts : {1e-4, 1e-5}) {
    ControllerOptions controller;
    controller.u_min_V = -30;
    controller.u_max_V = 150;
    controller.anti_windup = AntiWindup::kBackCalculation;
    ExportSpec spec = ThesisSpec(controller, ts);
    WriteFileAtomically(Path("c.yaml"), RenderExport("yaml", spec));
    WriteFileAtomically(Path("c.json"), RenderExport("json", spec));
    const std::string run = Python() + " " + script + " ";
    EXPECT_EQ(std::system((run + Path("c.yaml") + " " + Path("c.json")).c_str()), 0) << ts;
    for (RosDistro distro : {RosDistro::kHumble, RosDistro::kJazzy, RosDistro::kKilted}) {
      spec.ros_distro = distro;
      WriteFileAtomically(Path("c.ros2.yaml"), RenderExport("ros2", spec));
      EXPECT_EQ(std::system((run + Path("c.ros2.yaml")).c_str()), 0)
          << ts << " " << RosDistroName(distro);
    }
  }
}

// A loop built in Octave from what the .m describes (its coefficients, limits and anti-windup
// rule) gives, fed the measurements of pzt's verification run, the commands of that run: the
// same closed loop. Both anti-windup rules, driven into saturation.
TEST_F(export_ConsumerTest, ALoopBuiltFromTheMatlabFileReproducesTheVerification) {
  ASSERT_EQ(std::system("command -v octave >/dev/null 2>&1"), 0) << "GNU Octave is needed";
  for (AntiWindup aw : {AntiWindup::kClamping, AntiWindup::kBackCalculation}) {
    ControllerOptions controller = PidOnly();
    controller.u_min_V = -30;
    controller.u_max_V = 100;
    controller.anti_windup = aw;
    const ExportSpec spec = ThesisSpec(controller, 1e-4);
    WriteFileAtomically(Path("controller.m"), RenderExport("matlab", spec));
    const double f = ErrorFactor(spec);
    auto log = std::make_shared<std::ofstream>(Path("trace.txt"));
    const SampledController law = DeployedLaw("matlab", spec, false);
    const SampledController recorded = [law, log, f](double t, double u_ref, double y_m) {
      const double u = law(t, u_ref, y_m);
      char buf[100];
      std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g\n", u_ref * f, y_m * 1e6, u);
      *log << buf;
      return u;
    };
    SimulationOptions sim;
    sim.t_end_s = 0.1;
    const SampledDataResult run = SimulateSampledData(StageParams{}, spec.design.model.d_m_per_V,
                                                      std::make_shared<StepSignal>(80.0), recorded,
                                                      1e-4, sim, SampledStart::kRestAtZero);
    log->close();
    ASSERT_EQ(run.status, IntegrationStatus::kSuccess);
    std::ofstream(Path("loop.m"))
        << "source('controller.m');\n"
        << "data = load('trace.txt'); n = rows(data); u = zeros(n, 1); I = 0; D = 0;\n"
        << "saturated = 0;\n"
        << "for k = 1:n\n"
        << "  r = data(k, 1); y = data(k, 2); e = r - y; s = e; I_before = I;\n"
        << "  if k == 1\n    e_prev = e; s_prev = s;\n  else\n"
        << "    I = I + pid_z.i_c0 * e + pid_z.i_c1 * e_prev;\n"
        << "    D = pid_z.d_a1 * D + pid_z.d_b0 * s + pid_z.d_b1 * s_prev;\n  end\n"
        << "  u_cmd = pid_z.kp * e + I + D;\n"
        << "  u(k) = min(max(u_cmd, u_limits(1)), u_limits(2));\n"
        << "  if u(k) ~= u_cmd\n    saturated = saturated + 1;\n"
        << "    if strcmp(anti_windup, 'clamping') && ((u_cmd > u_limits(2) && e > 0) || "
           "(u_cmd < u_limits(1) && e < 0))\n"
        << "      I = I_before;\n"
        << "    elseif strcmp(anti_windup, 'back-calculation')\n"
        << "      I = I + aw_gain * (u(k) - u_cmd);\n    end\n  end\n"
        << "  e_prev = e; s_prev = s;\nend\n"
        << "printf('%d\\n', saturated);\n"
        << "fid = fopen('u.txt', 'w'); fprintf(fid, '%.17g\\n', u); fclose(fid);\n";
    ASSERT_EQ(Octave(dir_, "loop.m", "octave.log"), "");
    std::ifstream expected(Path("trace.txt")), got(Path("u.txt")), octave_log(Path("octave.log"));
    int saturated = 0;
    octave_log >> saturated;
    EXPECT_GT(saturated, 10) << AntiWindupName(aw);  // the anti-windup rule is exercised
    double r, y, u_pzt, u_octave, worst = 0;
    int n = 0;
    while (expected >> r >> y >> u_pzt) {
      ASSERT_TRUE(got >> u_octave) << "sample " << n;
      worst = std::max(worst, std::abs(u_octave - u_pzt));
      ++n;
    }
    EXPECT_GE(n, 1000);
    EXPECT_LE(worst, 1e-9 * 100) << AntiWindupName(aw) << ": largest difference " << worst << " V";
  }
}

// The .m's plant G beside its controller C: margin(C * G) runs in Octave, G's static gain is
// the stage's at rest (d (1 - alpha) per volt) and the sampled loop it predicts is stable with
// a positive phase margin, as pzt's verification of the same loop finds.
TEST_F(export_ConsumerTest, TheMatlabFileDefinesThePlantSoThatMarginWorks) {
  ASSERT_EQ(std::system("command -v octave >/dev/null 2>&1"), 0) << "GNU Octave is needed";
  const ExportSpec spec = ThesisSpec(PidOnly(), 1e-4, 3e-4);
  WriteFileAtomically(Path("controller.m"), RenderExport("matlab", spec));
  ASSERT_EQ(OctaveWithController(
                dir_, "plant_margin.m",
                "[gm, pm] = margin(C * G);\n"
                "p = pole(feedback(C * G, 1));\n"
                "printf('%.17g %.17g %.17g %.17g\\n', dcgain(G), gm, pm, max(abs(p)));\n",
                "m.log"),
            "");
  std::ifstream in(Path("m.log"));
  double dc = 0, gm = 0, pm = 0, largest_pole = 0;
  ASSERT_TRUE(in >> dc >> gm >> pm >> largest_pole) << "see " << Path("m.log");
  const StageParams stage;
  EXPECT_NEAR(dc, stage.d_m_per_V * (1 - stage.alpha) * 1e6, 1e-9 * std::abs(dc));
  EXPECT_GT(pm, 0);
  EXPECT_GT(gm, 1);
  EXPECT_LT(largest_pole, 1);
  VerifyOptions v;
  v.t_end_s = 0.05;
  EXPECT_TRUE(VerifyExport(spec, stage, v).stable);
}

// The python export in scipy: C as a dlti gives pzt's discrete PID on an error sequence
// (from zero, as the Octave test), G's static gain is the stage's at rest.
TEST_F(export_ConsumerTest, PythonFileGivesScipyDltiOfTheControllerAndThePlant) {
  ASSERT_EQ(std::system((Python() + " -c 'import scipy.signal' >/dev/null 2>&1").c_str()), 0)
      << "scipy is needed: apt-get install python3-scipy (scripts/quickstart.sh installs it)";
  const int n = 300;
  const std::vector<double> e_V = ErrorSequence_V(n);
  const ExportSpec spec = ThesisSpec(PidOnly(), 1e-4, 3e-4);
  WriteFileAtomically(Path("controller.py"), RenderExport("python", spec));
  const double f = ErrorFactor(spec);
  WriteColumn(Path("e.txt"), e_V, f);
  std::ofstream(Path("run.py")) << "import runpy, numpy as np\nfrom scipy import signal\n"
                                << "m = runpy.run_path('controller.py')\n"
                                << "e = np.loadtxt('e.txt')\n"
                                << "_, u = signal.dlsim(m['C'], e)\n"
                                << "np.savetxt('u.txt', u.ravel(), fmt='%.17g')\n"
                                << "A, B, C, D = (np.array(x) for x in m['C_plant'])\n"
                                << "dc = (C @ np.linalg.solve(np.eye(2) - A, B) + D).item()\n"
                                << "print('%.17g %s' % (dc, m['anti_windup']))\n";
  const std::string cmd = "cd '" + dir_.string() + "' && " + Python() + " run.py > py.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << Slurp(Path("py.log"));
  std::ifstream log(Path("py.log")), out(Path("u.txt"));
  double dc = 0;
  std::string anti_windup;
  ASSERT_TRUE(log >> dc >> anti_windup);
  const StageParams stage;
  EXPECT_NEAR(dc, stage.d_m_per_V * (1 - stage.alpha) * 1e6, 1e-9 * std::abs(dc));
  EXPECT_EQ(anti_windup, "clamping");
  DiscreteController pzt(spec.design);
  double scale = 0, worst = 0;
  for (int k = 0; k < n; ++k) {
    const double u_pzt = pzt.Step(e_V[k], 0.0);
    double u_py;
    ASSERT_TRUE(out >> u_py) << "sample " << k;
    scale = std::max(scale, std::abs(u_pzt));
    worst = std::max(worst, std::abs(u_py - u_pzt));
  }
  EXPECT_GT(scale, 100.0);
  EXPECT_LE(worst, 1e-9 * scale) << "largest difference " << worst << " V of " << scale;
}

}  // namespace
}  // namespace pzt
