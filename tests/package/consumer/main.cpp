// Uses each installed pzt library the way an outside program would, and checks the kernel
// against the thesis' table 5.4 (independent truth): exit 0 only if every check holds.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "pzt/export/controller_export.hpp"
#include "pzt/identify/model.hpp"
#include "pzt/thesis/thesis.hpp"
#include "pzt/tune/tuner.hpp"

namespace {

int failures = 0;

void Check(bool ok, const char* what) {
  std::printf("%s: %s\n", ok ? "ok" : "FAILED", what);
  if (!ok) ++failures;
}

}  // namespace

int main() {
  // pzt::core: the thesis' 80 V hybrid step under its IAE gains, rise time within 2 % of the
  // published one (the tolerance tests/thesis/thesis_test.cpp uses).
  const pzt::PublishedStepRow& row = pzt::ThesisStepTable().front();
  const pzt::StepRowResult step = pzt::RunThesisStep(row.index, row.gains);
  const double rise_ms = step.info.rise_time_0_90_s * 1e3;
  std::printf("thesis step: rise time %.4f ms, published %.4f ms\n", rise_ms, row.rise_time_ms);
  Check(std::abs(rise_ms - row.rise_time_ms) <= 0.02 * row.rise_time_ms,
        "pzt::core reproduces the thesis' rise time");
  // pzt::identify, pzt::tune, pzt::exporter: their registries are reachable and populated.
  Check(pzt::identify::FindModel("piezo-stage") != nullptr,
        "pzt::identify has the piezo-stage model");
  Check(!pzt::tune::TunerNames().empty(), "pzt::tune lists its tuners");
  Check(!pzt::ExportFormats().empty(), "pzt::exporter lists its formats");
  Check(std::filesystem::is_regular_file(PZT_INSTALLED_EXECUTABLE),
        "the package names the installed pzt program");
  return failures == 0 ? 0 : 1;
}
