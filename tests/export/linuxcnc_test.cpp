// The linuxcnc export in LinuxCNC itself: pid.so (and sum2.so) under halrun, in a configuration
// that already loads pid, on the stage as a halcompile'd HAL component, against the verified
// run of pzt's transcription of pid.c (--verify). halrun and halcompile come from Debian's
// linuxcnc-uspace and linuxcnc-uspace-dev (scripts/quickstart.sh installs them).

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "pzt/core/sampled_data.hpp"
#include "pzt/core/stage.hpp"
#include "pzt/export/controller_export.hpp"
#include "pzt/export/targets.hpp"
#include "pzt/io/table.hpp"
#include "support/scratch_dir.hpp"

namespace pzt {
namespace {

namespace fs = std::filesystem;

int Shell(const std::string& cmd) { return std::system(cmd.c_str()); }

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream b;
  b << in.rdbuf();
  return b.str();
}

class export_HalTest : public test_support::ScratchDirTest {
 protected:
  void SetUp() override {
    ScratchDirTest::SetUp();
    if (Shell("command -v halrun >/dev/null 2>&1 && command -v halcompile >/dev/null 2>&1") != 0)
      GTEST_SKIP() << "halrun / halcompile not installed: apt-get install linuxcnc-uspace "
                      "linuxcnc-uspace-dev (scripts/quickstart.sh installs them)";
    // rtapi_app refuses root without a fallback uid, which must reach the fifo directory.
    fs::permissions(dir_, fs::perms::all);
    env_ = "RTAPI_FIFO_PATH=" + Path("rtapi_fifo") + (::getuid() == 0 ? " RTAPI_UID=65534" : "");
  }
  void TearDown() override {
    for (const std::string& m : installed_)
      Shell("rm -f /usr/lib/linuxcnc/modules/" + m +
            ".so 2>/dev/null || sudo -n rm -f "
            "/usr/lib/linuxcnc/modules/" +
            m + ".so");
    ScratchDirTest::TearDown();
  }
  // halcompile --install (rtapi_app loads modules from its own directory only).
  void Install(const std::string& name, const std::string& comp) {
    Write(name + ".comp", comp);
    const std::string cd = "cd '" + dir_.string() + "' && ";
    const std::string log = " > '" + Path(name + ".halcompile.log") + "' 2>&1";
    ASSERT_TRUE(Shell(cd + "halcompile --install " + name + ".comp" + log) == 0 ||
                Shell(cd + "command -v sudo >/dev/null && sudo -n halcompile --install " + name +
                      ".comp >/dev/null 2>&1") == 0)
        << "halcompile --install failed (it writes /usr/lib/linuxcnc/modules: run as root or "
           "with passwordless sudo):\n"
        << Slurp(Path(name + ".halcompile.log"));
    installed_.push_back(name);
  }
  // Runs halrun on the INI and HAL files; returns its output.
  std::string HalRun(const std::string& ini, const std::string& hal) {
    const std::string out = Path("halrun.out");
    // One realtime session per machine (HAL's shared memory has one key): test cases run in
    // parallel by ctest take turns.
    Shell("cd '" + dir_.string() + "' && env " + env_ +
          " flock /tmp/pzt-halrun.lock timeout 120 halrun -i '" + ini + "' -f '" + hal + "' > '" +
          out + "' 2>&1");
    return Slurp(out);
  }

  // A module name of this test process (ctest runs test cases in parallel, and each installs
  // and removes its modules) and its HAL prefix.
  static std::string Module(const std::string& base) {
    return base + "_" + std::to_string(::getpid());
  }
  static std::string Hal(const std::string& module) {
    return std::regex_replace(module, std::regex("_"), "-");
  }

  std::string env_;
  std::vector<std::string> installed_;
};

// The stage as a HAL component, stepped as SimulateSampledData steps it: at each period the
// held voltage of the last period steps the hysteresis exactly (pzt_hysteresis of the c-header
// export, the stage and the model being the same), and [x, x'] follows the exact flow of the
// linear part over Ts. Pins carry the bits of u and x as u32 pairs for an exact record.
std::string PlantComponent(const std::string& name, const StageParams& plant, double ts,
                           const std::string& header) {
  const StageMotion<double> motion(plant);
  Eigen::Matrix3d aug = Eigen::Matrix3d::Zero();
  aug(0, 1) = ts;
  aug(1, 0) = motion.Acceleration(1.0, 0.0, 0.0, 0.0) * ts;
  aug(1, 1) = motion.Acceleration(0.0, 1.0, 0.0, 0.0) * ts;
  aug(1, 2) = ts;
  const Eigen::Matrix3d e = aug.exp();
  const double a_u = motion.Acceleration(0.0, 0.0, 1.0, 0.0);
  const double a_h = motion.Acceleration(0.0, 0.0, 0.0, 1.0);
  char buf[2400];
  std::snprintf(buf, sizeof buf,
                "component %s \"the piezo stage for pzt's tests\";\n"
                "pin in float volts \"held voltage [V]\";\n"
                "pin out float position \"displacement [machine unit]\";\n"
                "pin in float unit_per_m \"machine units per metre\";\n"
                "pin out u32 volts_hi; pin out u32 volts_lo;\n"
                "pin out u32 position_hi; pin out u32 position_lo;\n"
                "variable double plant_x = 0; variable double plant_v = 0;\n"
                "variable double plant_h = 0; variable double plant_u_held = 0;\n"
                "variable int plant_started = 0;\n"
                "function _;\nlicense \"GPL\";\n;;\n#include <string.h>\n#include \"%s\"\n"
                "static void bits(double v, unsigned *hi, unsigned *lo) {\n"
                "  unsigned long long b; memcpy(&b, &v, sizeof b);\n"
                "  *hi = (unsigned)(b >> 32); *lo = (unsigned)(b & 0xffffffffu);\n}\n"
                "FUNCTION(_) {\n  unsigned a, b;\n"
                "  if (plant_started) {\n    double c, x0 = plant_x, v0 = plant_v;\n"
                "    plant_h = pzt_hysteresis(plant_h, volts - plant_u_held);\n"
                "    plant_u_held = volts;\n"
                "    c = %.17g * volts + %.17g * plant_h;\n"
                "    plant_x = %.17g * x0 + %.17g * v0 + %.17g * c;\n"
                "    plant_v = %.17g * x0 + %.17g * v0 + %.17g * c;\n  }\n"
                "  plant_started = 1;\n  position = plant_x * unit_per_m;\n"
                "  bits(volts, &a, &b); volts_hi = a; volts_lo = b;\n"
                "  bits(position, &a, &b); position_hi = a; position_lo = b;\n}\n",
                name.c_str(), header.c_str(), a_u, a_h, e(0, 0), e(0, 1), e(0, 2), e(1, 0), e(1, 1),
                e(1, 2));
  return buf;
}

std::string Num17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

double FromBits(unsigned long long hi, unsigned long long lo) {
  const std::uint64_t b = (hi << 32) | lo;
  double v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

// The HAL lines of the exported file (its '#   ' comment lines), wired to the test's stage.
std::string SnippetLines(const std::string& file, const std::string& unit,
                         const std::string& plant) {
  std::string out;
  std::istringstream in(file);
  std::string line;
  bool hal = false;
  while (std::getline(in, line)) {
    if (line.rfind("# HAL", 0) == 0) hal = true;
    if (!hal || line.rfind("#   ", 0) != 0) continue;
    line = line.substr(4);
    if (line.rfind("loadrt pid ", 0) == 0) continue;  // the configuration loads pid itself
    line = std::regex_replace(line, std::regex("<your setpoint in " + unit + ">"), "");
    line = std::regex_replace(line, std::regex("<your enable signal>"), "");
    line = std::regex_replace(line, std::regex("<your displacement sensor in " + unit + ">"),
                              plant + ".0.position");
    line = std::regex_replace(line, std::regex("<your amplifier input, V>"), plant + ".0.volts");
    out += line + "\n";
  }
  return out;
}

// pzt's verified run of a target's law: its commands and the positions it saw [unit].
struct LoopRun {
  std::vector<double> commands_V, positions;
};
LoopRun VerifiedRun(const std::string& target, const ExportSpec& spec, int samples) {
  LoopRun run;
  const SampledController law = DeployedLaw(target, spec, false);
  const double ts = spec.design.discretization.sample_time_s;
  const double unit_per_m = LengthUnitPerMetre(spec.unit);
  SimulationOptions sim;
  sim.t_end_s = samples * ts;
  SimulateSampledData(
      StageParams{}, spec.design.model.d_m_per_V, std::make_shared<StepSignal>(80.0),
      [&](double t, double u_ref, double y) {
        run.positions.push_back(y * unit_per_m);
        run.commands_V.push_back(law(t, u_ref, y));
        return run.commands_V.back();
      },
      ts, sim, SampledStart::kRestAtZero);
  return run;
}

// The sampler's rows: the plant's u of the previous period (0 first), its x of this period.
LoopRun SampledRows(const std::string& out) {
  std::istringstream rows(out);
  std::string line;
  LoopRun hal;
  const std::regex row("^\\s*([0-9]+) ([0-9]+) ([0-9]+) ([0-9]+)\\s*$");
  while (std::getline(rows, line)) {
    std::smatch m;
    if (!std::regex_match(line, m, row)) continue;
    hal.commands_V.push_back(FromBits(std::stoull(m[1]), std::stoull(m[2])));
    hal.positions.push_back(FromBits(std::stoull(m[3]), std::stoull(m[4])));
  }
  return hal;
}

// The HAL lines that record the plant's pins, start the thread and print n + 1 rows.
std::string RecordAndRun(int n, const std::string& plant) {
  std::ostringstream hal;
  hal << "loadrt sampler depth=" << 8 * n << " cfg=uuuu\n"
      << "addf sampler.0 servo-thread\n"
      << "net pzt-u-hi " << plant << ".0.volts-hi => sampler.0.pin.0\n"
      << "net pzt-u-lo " << plant << ".0.volts-lo => sampler.0.pin.1\n"
      << "net pzt-x-hi " << plant << ".0.position-hi => sampler.0.pin.2\n"
      << "net pzt-x-lo " << plant << ".0.position-lo => sampler.0.pin.3\n"
      << "start\nloadusr -w halsampler -n " << n + 1 << "\n";
  return hal.str();
}

void ExpectSameRun(const LoopRun& hal, const LoopRun& pzt, int n, const std::string& what) {
  ASSERT_EQ(hal.commands_V.size(), static_cast<size_t>(n + 1)) << what;
  ASSERT_GE(pzt.commands_V.size(), static_cast<size_t>(n)) << what;
  double worst_u = 0, worst_x = 0, x_scale = 0;
  for (int k = 0; k < n; ++k) {
    worst_u = std::max(worst_u, std::abs(hal.commands_V[k + 1] - pzt.commands_V[k]));
    worst_x = std::max(worst_x, std::abs(hal.positions[k] - pzt.positions[k]));
    x_scale = std::max(x_scale, std::abs(pzt.positions[k]));
  }
  EXPECT_LE(worst_u, 1e-9 * 150) << what << ": largest difference " << worst_u << " V";
  EXPECT_LE(worst_x, 1e-9 * x_scale) << what << ": largest difference " << worst_x;
  EXPECT_GT(x_scale, 0) << what;
}

TEST_F(export_HalTest, PidSoBesideAnExistingPidLoadRunsTheVerifiedLoop) {
  const double ts = 1e-4;
  const int n = 400;
  for (const LengthUnit unit : {LengthUnit::kMillimetre, LengthUnit::kMicrometre}) {
    ControllerOptions controller;
    controller.u_min_V = -30;
    controller.u_max_V = 150;  // asymmetric: pid + sum2
    DiscretizationOptions disc;
    disc.sample_time_s = ts;
    ExportSpec spec;
    spec.design =
        DesignDiscreteController(controller, {62.61, 80.0102, 0.0301}, StageParams{}, disc);
    spec.unit = unit;
    spec.source = "gains.json";
    const std::string ini = RenderExport("linuxcnc", spec);
    Write("pzt.ini", ini);
    ASSERT_NE(ini.find("names=pid.0,...,pid.N-1,pzt-pid"), std::string::npos);
    Write("pzt_controller.h", RenderExport("c-header", spec));
    const std::string plant_module = Module("pzt_plant"), plant = Hal(plant_module);
    if (installed_.empty())
      Install(plant_module,
              PlantComponent(plant_module, StageParams{}, ts, Path("pzt_controller.h")));
    const LoopRun pzt = VerifiedRun("linuxcnc", spec, n);
    const double unit_per_m = LengthUnitPerMetre(unit);
    // A two-axis servo configuration loads pid with num_chan=2; the file's instruction turns
    // that line into names=pid.0,pid.1,pzt-pid.
    std::ostringstream hal;
    hal << "loadrt threads name1=servo-thread period1=" << std::lround(ts * 1e9) << "\n"
        << "loadrt pid names=pid.0,pid.1,pzt-pid\n"
        << "addf pid.0.do-pid-calcs servo-thread\naddf pid.1.do-pid-calcs servo-thread\n"
        << "loadrt " << plant_module << "\naddf " << plant << ".0 servo-thread\n"
        << "setp " << plant << ".0.unit-per-m " << Num17(unit_per_m) << "\n"
        << SnippetLines(ini, LengthUnitName(unit), plant) << "sets pzt-command "
        << Num17(80.0 * ErrorFactor(spec)) << "\nsets pzt-enable 1\n"
        << "show pin pid.1.Pgain\n"
        << RecordAndRun(n, plant);
    Write("pzt.hal", hal.str());
    const std::string out = HalRun(Path("pzt.ini"), Path("pzt.hal"));
    ASSERT_NE(out.find("pid.1.Pgain"), std::string::npos) << out;  // the existing channels
    ExpectSameRun(SampledRows(out), pzt, n, "pid.so, " + LengthUnitName(unit));
  }
}

TEST_F(export_HalTest, TheHybridComponentRunsTheVerifiedLaw) {
  // The whole hybrid law (observer, feedforward, PID, limits, anti-windup) as the exported
  // component, built by halcompile and run by halrun, against --verify's run of the same law.
  const double ts = 1e-4;
  const int n = 400;
  ControllerOptions controller;
  controller.u_min_V = -30;
  controller.u_max_V = 150;
  controller.anti_windup = AntiWindup::kBackCalculation;
  DiscretizationOptions disc;
  disc.sample_time_s = ts;
  ExportSpec spec;
  spec.design = DesignDiscreteController(controller, {62.61, 80.0102, 0.0301}, StageParams{}, disc);
  spec.unit = LengthUnit::kMicrometre;
  spec.source = "gains.json";
  Write("pzt_controller.h", RenderExport("c-header", spec));
  const std::string plant_module = Module("pzt_plant"), plant = Hal(plant_module);
  Install(plant_module, PlantComponent(plant_module, StageParams{}, ts, Path("pzt_controller.h")));
  // The exported component, renamed for this test process (a user's pzt_hybrid stays).
  const std::string hybrid_module = Module("pzt_hybrid"), hybrid = Hal(hybrid_module);
  Install(hybrid_module, std::regex_replace(RenderExport("linuxcnc-hybrid", spec),
                                            std::regex("component pzt_hybrid "),
                                            "component " + hybrid_module + " "));
  const LoopRun pzt = VerifiedRun("linuxcnc-hybrid", spec, n);
  Write("pzt.ini", "[EMPTY]\n");
  std::ostringstream hal;
  hal << "loadrt threads name1=servo-thread period1=" << std::lround(ts * 1e9) << "\n"
      << "loadrt pid num_chan=2\n"
      << "loadrt " << plant_module << "\nloadrt " << hybrid_module << "\n"
      << "addf " << plant << ".0 servo-thread\naddf " << hybrid << " servo-thread\n"
      << "setp " << plant << ".0.unit-per-m 1e6\n"
      << "setp " << hybrid << ".command " << Num17(80.0 * ErrorFactor(spec)) << "\n"
      << "net pzt-feedback " << plant << ".0.position => " << hybrid << ".feedback\n"
      << "net pzt-voltage " << hybrid << ".output => " << plant << ".0.volts\n"
      << RecordAndRun(n, plant);
  Write("pzt.hal", hal.str());
  const std::string out = HalRun(Path("pzt.ini"), Path("pzt.hal"));
  ExpectSameRun(SampledRows(out), pzt, n, "pzt_hybrid: " + out.substr(0, 2000));
}

}  // namespace
}  // namespace pzt
