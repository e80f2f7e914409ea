// A few cases of the impairment suite (impairments.hpp; scripts/identify_impairments.sh runs
// all of them): logs with known truth and one impairment, fitted by the default command (or
// the remedy the case names) and judged against the truth.

#include <gtest/gtest.h>

#include "pzt/identify/impairments.hpp"

namespace pzt::identify {
namespace {

ImpairmentVerdict Verdict(const std::string& impairment, int draw) {
  const ImpairmentResult r = RunImpairment(MakeImpairmentCase(impairment, draw, 1));
  return r.verdict;
}

// 10 nm of 1 kHz-filtered noise: the parameters right, the intervals under the noise model
// containing the truth, and no warning (the third-difference gate withheld them).
TEST(identify_Impairments, FilteredNoiseIsRight) {
  EXPECT_EQ(Verdict("filtered-1k", 1), ImpairmentVerdict::kRight);
}

// 1 % log creep moves gamma by 14 %: the misfit test says creep- or drift-like and withholds.
TEST(identify_Impairments, CreepIsCalledOut) {
  const ImpairmentResult r = RunImpairment(MakeImpairmentCase("creep-1%", 1, 1));
  EXPECT_EQ(r.verdict, ImpairmentVerdict::kHonest);
  EXPECT_FALSE(r.intervals);
  EXPECT_NE(r.first_warning.find("slow structure"), std::string::npos) << r.first_warning;
}

// Spikes with --loss huber: the robust scale lets the intervals through.
TEST(identify_Impairments, SpikesWithHuberAreRight) {
  EXPECT_EQ(Verdict("spikes-huber", 0), ImpairmentVerdict::kRight);
}

// One sample of delay, fitted with the delay fixed at 0: the misfit test fires.
TEST(identify_Impairments, AnUnmodelledDelayIsCalledOut) {
  EXPECT_EQ(Verdict("delay", 0), ImpairmentVerdict::kHonest);
}

}  // namespace
}  // namespace pzt::identify
