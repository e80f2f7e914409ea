// The generated-truth acceptance suite of pzt identify (truth_suite.hpp), case by case:
//   pzt_identify_suite [--cases N] [--first I] [--only I,J,...] [--seed S] [--multistart K]
//                      [--screening-starts K] [--always-search] [--markdown] [--coverage DRAWS]
//                      [--floor-steps F] [--truth-profile]
// prints one line per case and the summary; exit 0 when the suite passes, 1 when it does not,
// 2 on bad arguments. --multistart / --screening-starts replace the default command's values
// (to compare search strategies on the same cases). --coverage DRAWS instead fits each case
// from the truth on DRAWS fresh noise draws and counts how often its marginal and simultaneous
// 95 % intervals contain the truth (truth_suite.hpp, MeasureCoverage); exit 0. --floor-steps F
// instead prints each case's fit from the truth with the default and F-times shorter RK4 steps.
// --truth-profile instead prints, per identifiable parameter of the fit from the truth, the
// truth's distance by the Jacobian (standard errors) and by the profile likelihood.

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <glog/logging.h>

#include "flag_value.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/identify/testing/truth_suite.hpp"
#include "pzt/io/parse.hpp"

namespace {

void Usage() {
  std::cerr << "usage: pzt_identify_suite [--cases N] [--first I] [--only I,J,...] [--seed S] "
               "[--multistart K] [--screening-starts K] [--always-search] [--markdown] [--coverage "
               "DRAWS] [--floor-steps F] [--truth-profile]\n";
}

// One line per case: the RMSE over the generated noise of the fit started at the truth with the
// default RK4 steps and with steps `finer` times shorter (the model's own evaluation error).
int PrintFloor(const std::vector<int>& cases, uint64_t seed, int finer,
               const pzt::identify::IdentifyOptions& options) {
  using namespace pzt::identify;
  for (int i : cases) {
    const SuiteCase c = MakeSuiteCase(i, seed);
    const StageLog log = GenerateLog(c.truth, c.generate);
    IdentifyOptions fine = options;  // FitFromTruth applies the case's options itself
    fine.model.max_substeps *= finer;
    fine.model.stability_fraction /= finer;
    const double coarse_rmse = FitFromTruth(c, log, options).logs[0].rmse_m;
    const double fine_rmse = FitFromTruth(c, log, fine).logs[0].rmse_m;
    std::printf("%-44s fit from the truth: RMSE/noise %.4f, with %dx finer RK4 steps %.4f\n",
                c.Label().c_str(), coarse_rmse / c.generate.noise_m, finer,
                fine_rmse / c.generate.noise_m);
  }
  return 0;
}

// One line per case: the fit from the truth, and for each identifiable parameter how far out
// the truth lies by the Jacobian (standard errors) and by the profile likelihood (sqrt(delta
// chi^2) of a refit with the parameter held at the truth; m/k and b/k through m and b, k fixed).
// A truth inside the simultaneous level z by one and outside by the other shows where the
// cost is not quadratic.
int PrintTruthProfile(const std::vector<int>& cases, uint64_t seed,
                      const pzt::identify::IdentifyOptions& options) {
  using namespace pzt::identify;
  for (int i : cases) {
    const SuiteCase c = MakeSuiteCase(i, seed);
    const StageLog log = GenerateLog(c.truth, c.generate);
    const IdentifyResult fit = FitFromTruth(c, log, options);
    const Uncertainty& u = fit.uncertainty;
    std::printf("%-44s z %.3f:", c.Label().c_str(), u.simultaneous_z);
    if (!u.available) {
      std::printf(" no covariance (%s)\n", u.message.c_str());
      continue;
    }
    const ParameterSpec base = CaseSpec(c);
    const double scale = base.Setting("k").value / c.truth.k_N_per_m;
    const auto& params = fit.model->Parameters();
    for (const std::string name : {"m", "b", "d", "alpha", "beta", "gamma"}) {
      const double truth = name == "m"   ? c.truth.m_kg * scale
                           : name == "b" ? c.truth.b_Ns_per_m * scale
                                         : GetStageParameter(c.truth, name);
      size_t j = 0;
      while (j < u.names.size() && u.names[j] != name) ++j;
      if (j == u.names.size()) continue;
      const bool positive = name != "gamma";
      const double jacobian = positive
                                  ? std::log(truth / u.value[j]) / (u.std_error[j] / u.value[j])
                                  : (truth - u.value[j]) / u.std_error[j];
      ParameterSpec held = base;
      for (size_t q = 0; q < params.size(); ++q)
        if (held.physical[q].free) held.SetStart(params[q].name, fit.values[q]);
      held.Fix(name, truth);
      IdentifyOptions local = CaseOptions(c, options);
      local.model = fit.model_options;  // the same RK4 steps as the fit from the truth
      local.screening_starts = 0;
      local.multistart = 0;
      local.initial_state = fit.logs[0].initial_state == InitialStateKind::kEstimate
                                ? InitialStateChoice::kEstimate
                            : fit.logs[0].initial_state == InitialStateKind::kZeroHistory
                                ? InitialStateChoice::kZeroHistory
                                : InitialStateChoice::kRest;
      double profile = NAN;
      try {
        const IdentifyResult at = Identify({log}, held, local);
        profile =
            std::sqrt(std::max(0.0, 2.0 * (at.final_cost - fit.final_cost) / u.residual_variance));
      } catch (const std::exception&) {
      }
      std::printf("  %s: Jacobian %+.2f, profile %.2f", name.c_str(), jacobian, profile);
    }
    std::printf("\n");
    std::fflush(stdout);
  }
  return 0;
}

// One line per case: of the draws with intervals, how many contain the truth, per parameter
// (marginal / simultaneous) and all six at once.
int PrintCoverage(const std::vector<int>& cases, uint64_t seed, int draws,
                  const pzt::identify::IdentifyOptions& options) {
  using namespace pzt::identify;
  CoverageCount total;
  for (int i : cases) {
    const SuiteCase c = MakeSuiteCase(i, seed);
    const CoverageCount n = MeasureCoverage(c, draws, options);
    std::cout << c.Label() << ": " << n.with_intervals << "/" << n.draws
              << " draws with intervals; containing the truth (marginal/simultaneous):";
    for (int k = 0; k < kIdentifiable; ++k) {
      std::cout << " " << IdentifiableNames()[k] << " " << n.marginal[k] << "/"
                << n.simultaneous[k];
      total.marginal[k] += n.marginal[k];
      total.simultaneous[k] += n.simultaneous[k];
    }
    std::cout << "; all six " << n.all_marginal << "/" << n.all_simultaneous << "\n" << std::flush;
    total.draws += n.draws;
    total.with_intervals += n.with_intervals;
    total.all_marginal += n.all_marginal;
    total.all_simultaneous += n.all_simultaneous;
  }
  int marginal = 0, simultaneous = 0;
  for (int k = 0; k < kIdentifiable; ++k) {
    marginal += total.marginal[k];
    simultaneous += total.simultaneous[k];
  }
  const double intervals = kIdentifiable * std::max(total.with_intervals, 1);
  std::cout << "coverage over " << total.with_intervals << " fits with intervals (" << total.draws
            << " draws): marginal ci95 " << 100.0 * marginal / intervals
            << " % of the intervals (nominal 95 %), all six "
            << 100.0 * total.all_marginal / std::max(total.with_intervals, 1) << " %; simultaneous "
            << 100.0 * simultaneous / intervals << " %, all six "
            << 100.0 * total.all_simultaneous / std::max(total.with_intervals, 1)
            << " % (nominal >= 95 %)\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pzt::identify;
  // Ceres reports failed residual evaluations and rank-deficient covariances through glog; the
  // verdicts say what matters, so glog stays quiet below fatal (as in pzt identify).
  FLAGS_minloglevel = google::GLOG_FATAL;
  int cases = 48, first = 0;
  std::vector<int> only;  // case indices instead of first .. first + cases - 1
  uint64_t seed = 1;
  bool markdown = false, truth_profile = false;
  int coverage_draws = 0, floor_finer = 0;
  IdentifyOptions options;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&] { return FlagValue(argc, argv, &i); };
      if (a == "--cases")
        cases = static_cast<int>(pzt::ToInteger(next(), "--cases", 1, 100000));
      else if (a == "--seed")
        seed = static_cast<uint64_t>(pzt::ToInteger(next(), "--seed", 0));
      else if (a == "--multistart")
        options.multistart = static_cast<int>(pzt::ToInteger(next(), "--multistart", 0, 1000));
      else if (a == "--screening-starts")
        options.screening_starts =
            static_cast<int>(pzt::ToInteger(next(), "--screening-starts", 0, 1000));
      else if (a == "--always-search")
        options.always_search = true;
      else if (a == "--first")
        first = static_cast<int>(pzt::ToInteger(next(), "--first", 0, 100000));
      else if (a == "--only") {
        std::string list = next();
        for (size_t pos = 0; pos <= list.size();) {
          const size_t comma = std::min(list.find(',', pos), list.size());
          only.push_back(
              static_cast<int>(pzt::ToInteger(list.substr(pos, comma - pos), "--only", 0, 100000)));
          pos = comma + 1;
        }
      } else if (a == "--coverage")
        // At most 7918: the noise seeds of case i's draws stay clear of case i + 1's.
        coverage_draws = static_cast<int>(pzt::ToInteger(next(), "--coverage", 1, 7918));
      else if (a == "--floor-steps")
        floor_finer = static_cast<int>(pzt::ToInteger(next(), "--floor-steps", 2, 64));
      else if (a == "--truth-profile")
        truth_profile = true;
      else if (a == "--markdown")
        markdown = true;
      else
        throw pzt::InvalidArgument("unknown argument '" + a + "'");
    }
    options.Validate();
  } catch (const std::exception& e) {
    std::cerr << "pzt_identify_suite: error: " << e.what() << "\n";
    Usage();
    return 2;
  }
  if (only.empty())
    for (int i = first; i < first + cases; ++i) only.push_back(i);
  if (coverage_draws > 0) return PrintCoverage(only, seed, coverage_draws, options);
  if (floor_finer > 0) return PrintFloor(only, seed, floor_finer, options);
  if (truth_profile) return PrintTruthProfile(only, seed, options);
  std::vector<CaseVerdict> verdicts;
  if (markdown)
    std::cout << "| case | verdict | worst error | worst in half-widths | RMSE/noise | RMSE/"
                 "estimated noise | initial state | warnings | s | search beyond two full fits |\n"
                 "|---|---|---|---|---|---|---|---|---|---|\n";
  for (int i : only) {
    CaseVerdict v;
    try {
      v = JudgeCase(MakeSuiteCase(i, seed), options);
    } catch (const std::exception& e) {
      std::cout << MakeSuiteCase(i, seed).Label() << ": ERROR " << e.what() << "\n";
      v.label = MakeSuiteCase(i, seed).Label();
      verdicts.push_back(v);
      continue;
    }
    int worst = 0;
    for (int k = 1; k < kIdentifiable; ++k)
      if (std::abs(v.error[k]) > std::abs(v.error[worst])) worst = k;
    const std::string verdict = v.confidently_wrong ? "CONFIDENTLY WRONG (" + v.failed + ")"
                                : !v.right          ? "wrong (" + v.failed + ")"
                                : !v.rmse_ok        ? "right, RMSE high"
                                : !v.right_marginal ? "right (jointly)"
                                                    : "right";
    char line[512];
    std::snprintf(
        line, sizeof line,
        markdown ? "| %s | %s | %s %+.3f %% (floor %+.3f %%) | %.1f | %.3f | %.3f%s | %s | "
                   "%d | %.2f | %s |\n"
                 : "%-44s %-22s worst %-5s %+8.3f %% (floor %+.3f %%, %.1f half-widths)"
                   "  RMSE/noise %.3f (estimated %.3f%s)  %s  warnings %d  %.2f s  %s\n",
        v.label.c_str(), verdict.c_str(), IdentifiableNames()[worst].c_str(), 100 * v.error[worst],
        100 * v.floor_error[worst], v.half_widths[worst], v.rmse_over_noise,
        v.rmse_over_estimated_noise, v.intervals ? "" : ", no intervals",
        v.chosen_initial_state.c_str(), v.warnings, v.seconds, v.search.c_str());
    std::cout << line << std::flush;
    verdicts.push_back(v);
  }
  const SuiteSummary s = Summarize(verdicts);
  std::cout << (markdown ? "\n" : "") << "suite seed " << seed << ": " << s.right << "/" << s.cases
            << " right (" << 100.0 * s.right / std::max(s.cases, 1)
            << " %, need 95 %; undetermined parameters judged by the simultaneous intervals; "
            << s.right_marginal << " right by the marginal ones), " << s.confidently_wrong
            << " confidently wrong (need 0), " << s.rmse_failures
            << " right fits with RMSE > 1.05 x noise (need 0); fits " << s.seconds
            << " s: " << (s.Passed() ? "PASSED" : "FAILED") << "\n";
  return s.Passed() ? 0 : 1;
}
