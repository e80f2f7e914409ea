// Suites: the shipped suite files load, bad files are refused by field, and best-known costs
// set the targets (so that they do not depend on the runs of one sweep).

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/sweep/records.hpp"
#include "pzt/sweep/stats.hpp"
#include "pzt/sweep/suite.hpp"

namespace pzt::sweep {
namespace {

namespace fs = std::filesystem;

const std::string kSuites = std::string(PZT_SOURCE_DIR) + "/datasets/suites";

TEST(bench_Suite, EveryShippedSuiteLoadsWithBestKnownCosts) {
  const auto files = SuiteFiles({kSuites});
  ASSERT_FALSE(files.empty());
  for (const auto& file : files) {
    const Suite s = LoadSuite(file);
    EXPECT_GE(s.problems.size(), 4u) << file;
    for (const auto& p : s.problems) {
      EXPECT_TRUE(std::isfinite(p.best_known)) << p.name;
      EXPECT_FALSE(p.hard.empty()) << p.name;
      for (size_t a = 0; a + 1 < p.args.size(); ++a)
        if (p.args[a] == "--plant" || p.args[a] == "--model") {
          EXPECT_TRUE(fs::exists(p.args[a + 1])) << p.args[a + 1];
        }
    }
  }
  EXPECT_EQ(fs::path(FindSuiteFile("tuning-v1", {kSuites})).filename(), "tuning-v1.json");
  EXPECT_THROW(FindSuiteFile("no-such-suite", {kSuites}), InvalidArgument);
}

std::string Write(const std::string& name, const std::string& text) {
  const fs::path file = fs::path(::testing::TempDir()) /
                        ("pzt_suite_" + std::to_string(::getpid()) + "_" + name + ".json");
  std::ofstream(file) << text;
  return file.string();
}

std::string LoadError(const std::string& text) {
  const std::string file = Write("bad", text);
  try {
    LoadSuite(file);
  } catch (const InputError& e) {
    fs::remove(file);
    return e.what();
  }
  fs::remove(file);
  return "loaded";
}

TEST(bench_Suite, BadFilesAreRefusedNamingTheField) {
  const std::string head =
      R"({"suite": "s", "version": 1, "description": "d", "tuners": ["pso"], "budget": 10,
          "seeds": 1, "problems": )";
  EXPECT_NE(LoadError(head + "[]}").find("problems"), std::string::npos);
  EXPECT_NE(LoadError(head + R"([{"name": "A b", "hard": "h", "args": [], "index": "IAE"}]})")
                .find("problems[0].name"),
            std::string::npos);
  EXPECT_NE(LoadError(head + R"([{"name": "a", "hard": "h", "args": [], "index": "XAE"}]})")
                .find("problems[0].index"),
            std::string::npos);
  EXPECT_NE(LoadError(head + R"([{"name": "a", "hard": "h", "args": "x", "index": "IAE"}]})")
                .find("problems[0].args"),
            std::string::npos);
  EXPECT_NE(LoadError(head + R"([{"name": "a", "hard": "h", "args": [], "index": "IAE",
                                  "best_known": {"found_by": "x"}}]})")
                .find("problems[0].best_known.cost"),
            std::string::npos);
  EXPECT_EQ(LoadError(head + R"([{"name": "a", "hard": "h", "args": [], "index": "IAE"}]})"),
            "loaded");
}

TEST(bench_Suite, BestKnownCostsSetTheTargetsUnlessARunBeatsThem) {
  RunRecord r;
  r.key = {"pso", IndexKind::kIAE, 1};
  r.best_cost = 2.0;
  r.history = {{1, 2.0}};
  const std::vector<RunRecord> runs = {r};
  EXPECT_EQ(ComputeTargets(runs).at(IndexKind::kIAE)[0], TargetValue(2.0, 1e-1));
  EXPECT_EQ(ComputeTargets(runs, {{IndexKind::kIAE, 1.5}}).at(IndexKind::kIAE)[0],
            TargetValue(1.5, 1e-1));
  EXPECT_EQ(ComputeTargets(runs, {{IndexKind::kIAE, 3.0}}).at(IndexKind::kIAE)[0],
            TargetValue(2.0, 1e-1));
}

}  // namespace
}  // namespace pzt::sweep
