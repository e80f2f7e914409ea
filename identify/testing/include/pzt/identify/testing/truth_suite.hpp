#pragma once
// The generated-truth acceptance suite of `pzt identify`: logs from random stage parameters
// under conditions the fit does not assume (starts of every kind, held input, delay, drift,
// sensor offsets, two sample rates), each fitted by the default command and judged against the
// truth. A fit is right when all six identifiable parameters (m/k, b/k, d, alpha, beta, gamma)
// are within 0.5 %, or, for the parameters the log cannot determine that well (a fit started
// at the truth is itself more than 0.5 % off, or its interval is wider: the noise floor), the
// simultaneous 95 % intervals (uncertainty.hpp, Bonferroni) contain the truth, each no more
// than kMaxIntervalInflation times as wide as the fit from the truth's: a fit with three
// undetermined parameters then has at least a 95 % chance to be right, where three marginal
// intervals together would have about 86 %. The verdict by the marginal ci95 is counted too
// (right_marginal). A fit is confidently wrong when some parameter is more than 0.5 % off and the
// truth lies more than 5 interval half-widths away. The suite passes when at least 95 % of the fits
// are right, none is confidently wrong, and every right fit has RMSE <= 1.05 x the noise.
// Run by pzt_identify_suite (scripts/identify_suite.sh) and, on a few cases, by the tests.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "pzt/identify/identify.hpp"
#include "pzt/identify/testing/generate.hpp"

namespace pzt::identify {

struct SuiteCase {
  int index = 0;
  StageParams truth;
  GenerateOptions generate;
  // What a user knows of the setup and tells the fit: the DAC's hold (--input-hold), and a
  // delay or drift term to estimate (--free delay, --free drift).
  bool free_delay = false, free_drift = false;
  std::string Label() const;  // "7 multisine zero-history 2 kHz zoh delay=2"
};

// Case i of the suite of `seed`: excitation i % 4, start kind (i / 4) % 3, 10 kHz or 2 kHz by
// (i / 12) % 2; every stage parameter but n multiplied by 2^U(-1.5, 1.5); 1 s, 10 nm noise, a
// sensor offset U(-20, 20) um; a held input for one case in four, a 1-3 sample delay for one in
// six, a drift U(-2, 2) um/s for one in six (independent draws).
SuiteCase MakeSuiteCase(int index, uint64_t seed);

// What the default command is told about the case, as a user who knows the log would: the
// free terms (delay, drift) it was generated with, and its input hold.
ParameterSpec CaseSpec(const SuiteCase& c);
IdentifyOptions CaseOptions(const SuiteCase& c, const IdentifyOptions& base);

constexpr int kIdentifiable = 6;
// An interval wider than this times the fit from the truth's does not count as coverage (a
// local minimum in a flatter region of the cost has wider intervals).
constexpr double kMaxIntervalInflation = 1.5;
const std::array<std::string, kIdentifiable>& IdentifiableNames();  // m/k, b/k, d, ...
// The identifiable parameters of a stage, in IdentifiableNames() order.
std::array<double, kIdentifiable> IdentifiableValues(const StageParams& s);
// The 95 % interval of identifiable parameter i from the result, marginal or simultaneous
// (uncertainty.hpp), or false when it has none (withheld, rank-deficient, or not free).
bool IdentifiableInterval(const IdentifyResult& r, int i, bool simultaneous, double* low,
                          double* high);

struct CaseVerdict {
  std::string label;
  bool right = false, confidently_wrong = false, rmse_ok = false;
  bool right_marginal = false;  // the undetermined parameters judged by their marginal ci95
  std::array<double, kIdentifiable> error{};        // relative error of the default fit
  std::array<double, kIdentifiable> floor_error{};  // of the fit started at the truth
  std::array<double, kIdentifiable> half_widths{};  // |error| in 95 % half-widths (NaN: none)
  double rmse_over_noise = 0.0;                     // RMSE / the generated noise
  // What the fit itself can see: RMSE over the noise it estimates from its residual, and that
  // residual's lag-1 correlation; whether it gave intervals.
  double rmse_over_estimated_noise = 0.0, residual_lag1 = 0.0;
  bool intervals = false;
  double seconds = 0.0;  // wall time of the default fit
  int warnings = 0;
  std::string chosen_initial_state;
  std::string
      search;  // how the fit searched beyond the default start and two full fits: "no search"
               // (the default start left white noise), "escalated 4, regridded 2, ..."
  std::string failed;  // the parameters that make the fit wrong, comma-separated
};

// Fits the case's log with `options` (the default command's unless changed; the case's hold
// and free terms are applied) and a fit started at the truth, and judges it.
CaseVerdict JudgeCase(const SuiteCase& c, const IdentifyOptions& options);

// The fit of the case's log started at the truth, in the initial-state kind it was generated
// with, no search (the noise floor of JudgeCase).
IdentifyResult FitFromTruth(const SuiteCase& c, const StageLog& log,
                            const IdentifyOptions& options);

// How often the intervals of fits started at the truth contain it, over `draws` fresh noise
// draws of case c's log (seeds outside the suite's): per identifiable parameter, marginal and
// simultaneous, and all six at once. Fits whose intervals are withheld or rank-deficient count
// as draws without intervals.
struct CoverageCount {
  int draws = 0, with_intervals = 0;
  std::array<int, kIdentifiable> marginal{}, simultaneous{};
  int all_marginal = 0, all_simultaneous = 0;
  // Per fit with intervals: (fitted - truth) / standard error of each parameter, in log space
  // from its marginal ci95 (log(high / low) / 3.92); about unit RMS when the intervals are
  // right, a far steadier reading than the counts over a few dozen draws.
  std::vector<std::array<double, kIdentifiable>> z;
};
CoverageCount MeasureCoverage(const SuiteCase& c, int draws, const IdentifyOptions& options);
// Counts one fit into count: a draw, with intervals or not, and which contain the truth.
void CountCoverage(const IdentifyResult& fit, const std::array<double, kIdentifiable>& truth,
                   CoverageCount* count);

struct SuiteSummary {
  int cases = 0, right = 0, right_marginal = 0, confidently_wrong = 0, rmse_failures = 0;
  double seconds = 0.0;
  bool Passed() const {
    return cases > 0 && right >= 0.95 * cases && confidently_wrong == 0 && rmse_failures == 0;
  }
};
SuiteSummary Summarize(const std::vector<CaseVerdict>& verdicts);

}  // namespace pzt::identify
