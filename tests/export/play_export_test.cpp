// The Prandtl-Ishlinskii model's controller in export: the discrete feedforward is the inverse
// operator (its output driven through the operator gives d u_ref back), the c-header runs it
// (compiled as C99 and C++17, against DiscreteController), json carries the operator and its
// inverse, and the formats whose law cannot hold it refuse.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/export/controller_export.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/table.hpp"
#include "support/c_consumer.hpp"
#include "support/scratch_dir.hpp"

namespace pzt {
namespace {

// A fit.json of `pzt identify --model pi` as the reader takes it (weights of the PI P-885.91
// fit's order of magnitude, one at 0).
StageParams PiStage() {
  nlohmann::json fit = {{"model", "pi"}};
  auto& p = fit["parameters"];
  p = {{"m", 15.1}, {"b", 4787.0}, {"k", 3e5}, {"r_max", 1.8}, {"g2", 0.0}, {"creep_1s", 0.0}};
  for (int j = 0; j < 15; ++j) p["w" + std::to_string(j)] = j == 13 ? 0.0 : 8.6e-6 / (1.0 + 3 * j);
  return StageFromJson(fit, "fit.json");
}

class export_PlayTest : public test_support::ScratchDirTest {
 protected:
  ExportSpec Spec(LoopMode mode) const {
    ExportSpec s;
    DiscretizationOptions o;
    o.sample_time_s = 1e-4;
    ControllerOptions c;
    c.mode = mode;
    c.u_min_V = -1.0;
    c.u_max_V = 5.0;
    s.design = DesignDiscreteController(c, {2.0, 300.0, 1e-4}, PiStage(), o);
    s.unit = LengthUnit::kMicrometre;
    s.source = "gains.json";
    return s;
  }
};

double Reference(int k) {  // a triangle with nested reversals, in V of u_ref
  const double t = k * 1e-4;
  return 2.0 * std::abs(std::sin(40.0 * t)) * (1.0 - t) + 0.4 * std::sin(310.0 * t);
}

TEST_F(export_PlayTest, FeedforwardIsTheExactInverse) {
  const ExportSpec spec = Spec(LoopMode::kFeedforward);
  ASSERT_TRUE(spec.design.inverse);
  const PlayOperator& op = *spec.design.model.play;
  DiscreteController controller(spec.design);
  PlayPath<double> plant;  // the operator driven by the controller's (held) outputs
  const double d = spec.design.model.d_m_per_V;
  for (int k = 0; k < 3000; ++k) {
    const double u = controller.Step(Reference(k), 0.0);
    if (k == 0)
      plant = PlayPath<double>(op, u);
    else
      plant.MoveTo(u);
    ASSERT_NEAR(plant.anchor_output(), d * Reference(k), 1e-12 * d) << "sample " << k;
  }
}

TEST_F(export_PlayTest, JsonCarriesTheOperatorAndItsInverse) {
  const ExportSpec spec = Spec(LoopMode::kHybrid);
  const nlohmann::json doc = nlohmann::json::parse(RenderExport("json", spec));
  const PlayOperator inverse = spec.design.model.play->Inverse();
  EXPECT_EQ(doc["feedforward"]["inverse_operator"]["weights_V_per_m"].get<std::vector<double>>(),
            inverse.weights);
  EXPECT_EQ(doc["feedforward"]["inverse_operator"]["thresholds_m"].get<std::vector<double>>(),
            inverse.thresholds);
  // The plant reads back as the same PI stage.
  const StageParams back = StageFromJson(doc["plant"], "ctl.json");
  ASSERT_TRUE(back.play);
  EXPECT_EQ(back.play->weights, spec.design.model.play->weights);
  EXPECT_EQ(back.d_m_per_V, spec.design.model.d_m_per_V);
}

TEST_F(export_PlayTest, FormatsWithoutAPlaceForTheInverseRefuse) {
  for (const char* format : {"ros2", "linuxcnc", "linuxcnc-hybrid", "matlab", "python"})
    EXPECT_THROW(RenderExport(format, Spec(LoopMode::kHybrid)), InvalidArgument) << format;
  EXPECT_NO_THROW(RenderExport("ros2", Spec(LoopMode::kPid)));
}

TEST_F(export_PlayTest, AFitWithTheEvenTermIsRefusedNamingIt) {
  nlohmann::json fit = StageToJson(PiStage());
  EXPECT_EQ(StageFromJson(fit, "plant.json").play->thresholds, PiStage().play->thresholds);
  fit = {{"model", "pi"},
         {"parameters",
          {{"m", 15.1}, {"b", 4787.0}, {"k", 3e5}, {"r_max", 1.8}, {"w0", 1e-6}, {"g2", 1e-9}}}};
  try {
    StageFromJson(fit, "fit.json");
    ADD_FAILURE() << "a non-zero g2 was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fit.json: field 'parameters.g2'"), std::string::npos)
        << e.what();
  }
}

TEST_F(export_PlayTest, CHeaderRunsTheInverseOperator) {
  const ExportSpec spec = Spec(LoopMode::kHybrid);
  WriteFileAtomically(Path("pzt_controller.h"), RenderExport("c-header", spec));
  const double um_per_V = 1e6 * spec.design.model.d_m_per_V;
  const int n = 2000;
  std::ostringstream r;
  r << "(2.0 * fabs(sin(40.0 * t)) * (1.0 - t) + 0.4 * sin(310.0 * t)) * " << std::setprecision(17)
    << um_per_V;
  test_support::WriteStepLoopMain(dir_, n, "k * 1e-4", r.str(),
                                  "0.8 * r + 0.05 * ((k * 7919) % 13 - 6)");
  const std::vector<std::string> outputs = test_support::CompileAndRunAsC99AndCxx17(dir_);
  ASSERT_EQ(outputs.size(), 2u) << "gcc -std=c99 / g++ -std=c++17 failed on the header";
  for (const std::string& output : outputs) {
    std::ifstream out(output);
    DiscreteController reference(spec.design);
    for (int k = 0; k < n; ++k) {
      double u_c;
      ASSERT_TRUE(out >> u_c) << output << " sample " << k;
      const double r_um = Reference(k) * um_per_V;
      const double y_um = 0.8 * r_um + 0.05 * ((k * 7919) % 13 - 6);
      const double u = reference.Step(r_um / um_per_V, y_um * 1e-6);
      ASSERT_NEAR(u_c, u, 1e-9 * (std::abs(u) + 1.0)) << output << " sample " << k;
    }
  }
}

}  // namespace
}  // namespace pzt
