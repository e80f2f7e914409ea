#include "pzt/core/observer.hpp"

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/core/step_metrics.hpp"
#include "test_util.hpp"

namespace pzt {
namespace {

TEST(core_Observer, GainPlacesTheRequestedPoles) {
  const ObserverDesign d = DesignObserver(StageParams{}, {-10, -11, -12});
  EXPECT_NEAR(d.eigenvalues[0].real(), -10, 1e-4);
  EXPECT_NEAR(d.eigenvalues[1].real(), -11, 1e-4);
  EXPECT_NEAR(d.eigenvalues[2].real(), -12, 1e-4);
  for (const auto& e : d.eigenvalues) EXPECT_NEAR(e.imag(), 0.0, 1e-4);
  // docs/model.md#observer-and-feedforward: L = place(A', C', [-10 -11 -12])' =
  // [-1984.82, 3.86712e6, -0.009548].
  EXPECT_NEAR(d.L[0], -1984.82, 0.01);
  EXPECT_NEAR(d.L[1], 3.86712e6, 10.0);
  EXPECT_NEAR(d.L[2], -0.009548, 1e-6);
}

TEST(core_Observer, PlacesOtherPolesToo) {
  const ObserverDesign d = DesignObserver(StageParams{}, {-500, -800, -1200});
  const double poles[] = {-500, -800, -1200};
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(d.eigenvalues[i].real(), poles[i], 1e-3 * -poles[i]);
}

TEST(core_Observer, RejectsRepeatedPoles) {
  EXPECT_THROW(DesignObserver(StageParams{}, {-10, -10, -12}), InvalidArgument);
}

TEST(core_Observer, DrivenByTheAppliedVoltageItTracksTheHysteresis) {
  // docs/model.md#observer-and-feedforward: the estimate then equals h and the feedforward error is
  // the mechanical lag only,
  // +-2.10 um on the 1 Hz triangle.
  LoopSpec<double> spec;
  spec.controller.mode = LoopMode::kFeedforward;
  spec.controller.observer_drive = ObserverDrive::kAppliedVoltage;
  spec.reference = std::make_shared<TriangleSignal>(80.0, 1.0);
  spec = PrepareLoopSpec(spec);
  Trace trace;
  SimulateTrace(spec, testing::TraceEvery(1e-5), &trace);
  double worst_estimate = 0.0;
  std::vector<double> error_um(trace.size());
  for (size_t i = 0; i < trace.size(); ++i) {
    worst_estimate = std::max(worst_estimate, std::abs(trace.h_m[i] - trace.hhat_m[i]));
    error_um[i] = (spec.plant.d_m_per_V * trace.u_ref_V[i] - trace.x_m[i]) * 1e6;
  }
  EXPECT_LT(worst_estimate, 1e-9);
  const ErrorStats stats = ComputeErrorStats(trace.t_s, error_um, 0.0, 1.0);
  EXPECT_NEAR(stats.min, -2.10, 0.01);
  EXPECT_NEAR(stats.max, 2.10, 0.01);
}

}  // namespace
}  // namespace pzt
