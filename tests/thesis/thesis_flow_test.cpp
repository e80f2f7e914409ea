// The thesis' tuning flow (pzt tune-thesis): its rows are the thesis' table 5.3 / 5.4 rows, rerun.

#include <gtest/gtest.h>

#include "pzt/thesis/thesis.hpp"
#include "pzt/thesis/thesis_flow.hpp"

namespace pzt::thesis {
namespace {

TEST(thesis_ThesisFlow, RowsMatchTheThesisAndLocalTunersNeverLoseTheirStart) {
  ThesisFlowOptions o;
  o.comparison_tuners = {"nlopt:LN_BOBYQA"};
  o.comparison_budget = 40;
  const ThesisFlowResult r = RunThesisFlow(o);
  ASSERT_EQ(r.rows.size(), ThesisStepTable().size());
  ASSERT_EQ(r.comparison.size(), r.rows.size());
  for (size_t i = 0; i < r.rows.size(); ++i) {
    const auto& row = r.rows[i];
    const StepRowResult reference = RunThesisStep(row.published.index, row.published.gains);
    const double expected = reference.indices.Get(row.published.index);
    // The cost runs the exponential collocation, the reference Dormand-Prince.
    EXPECT_NEAR(row.thesis_cost, expected, 5e-6 * expected);
    EXPECT_NEAR(row.thesis_info.rise_time_0_90_s, reference.info.rise_time_0_90_s, 1e-9);
    EXPECT_EQ(row.thesis_init.result.evaluations, 80);
    EXPECT_EQ(row.uniform.result.evaluations, 80);
    // The local tuner starts at the thesis gains, so it can only match or beat them.
    EXPECT_LE(r.comparison[i].result.value, row.thesis_cost);
    EXPECT_GE(r.comparison[i].improvement_pct(), 0.0);
  }
}

}  // namespace
}  // namespace pzt::thesis
