// The exported files in the programs that read them: the MATLAB file in GNU Octave with the
// control package (installed by scripts/quickstart.sh), against pzt's discrete controller.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/core/table.hpp"
#include "pzt/export/controller_export.hpp"
#include "support/scratch_dir.hpp"

namespace pzt {
namespace {

namespace fs = std::filesystem;

using ConsumerTest = test_support::ScratchDirTest;

// The error sequence starts at zero (a stage at rest), where pzt's start rule and zero initial
// states agree; it then exercises every coefficient: a ramp, a step and a sine.
std::vector<double> ErrorSequence_V(int n) {
  std::vector<double> e(n);
  for (int k = 0; k < n; ++k)
    e[k] = k == 0 ? 0.0 : 0.5 * k / n + (k > n / 3 ? 2.0 : 0.0) + std::sin(0.37 * k);
  return e;
}

TEST_F(ConsumerTest, MatlabFileRunsInOctaveAndMatchesPztsDiscreteController) {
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
    WriteFileAtomically(Path("controller.m"), RenderExport(ExportFormat::kMatlab, spec));
    const double f = ErrorFactor(spec);
    {
      std::ofstream in(Path("e.txt"));
      char buf[40];
      for (double e : e_V) {
        std::snprintf(buf, sizeof buf, "%.17g\n", e * f);
        in << buf;
      }
    }
    // Derivative on the error: u = C e. On the measurement with u_ref = 0: e = -y, so
    // u = C_pi e - C_d y = (C_pi + C_d) e.
    std::ofstream(Path("run.m"))
        << "source('controller.m');\n"
        << "e = load('e.txt'); t = (0:numel(e) - 1)' * Ts;\n"
        << "u = lsim(C_pi, e, t) + lsim(C_d, e, t);\n"
        << "fid = fopen('u.txt', 'w'); fprintf(fid, '%.17g\\n', u); fclose(fid);\n";
    const std::string cmd =
        "cd '" + dir_.string() +
        "' && octave --no-gui --no-window-system --quiet run.m > octave.log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << "octave failed; see " << Path("octave.log");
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

}  // namespace
}  // namespace pzt
