#include "global_search.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/identify/diagnostics.hpp"

namespace pzt::identify::detail {

// Whether Identify runs a second global search after the first one's result (docs/identify.md,
// "Global search"): windows cut from a longer run have the most local minima (the estimated
// first state trades off against the parameters), so when the fit of one still does not leave
// white noise, the search runs again with twice the draws from another seed, with the state
// estimated. Without a global search the first time (every parameter given, none free, or the
// default start's fit white) the second would repeat the same fit.
bool SecondSearchFollows(const IdentifyOptions& options, const IdentifyResult& first) {
  const bool windows = std::all_of(first.logs.begin(), first.logs.end(), [](const LogFit& f) {
    return f.initial_state == InitialStateKind::kEstimate;
  });
  const bool may_estimate = options.initial_state == InitialStateChoice::kAuto ||
                            options.initial_state == InitialStateChoice::kEstimate;
  const bool explained =
      ResidualIsWhiteNoise(first.logs) || (TopsAttenuated(first.logs) && !first.misfit.Fired());
  return options.screening_starts > 0 && first.screened > 0 && windows && may_estimate &&
         !explained;
}

IdentifyResult GlobalSearch::SearchAndFit(const std::vector<StageLog>& logs,
                                          const ParameterSpec& spec, const IdentifyOptions& options,
                                          bool second) {
  spec.Validate();
  options.Validate();
  if (logs.empty()) throw InvalidArgument("Identify: no logs to fit");
  for (const StageLog& log : logs) CheckStageLog(log, 3);
  return GlobalSearch(logs, spec, options, second).Search();
}

GlobalSearch::GlobalSearch(const std::vector<StageLog>& logs, const ParameterSpec& spec,
                           const IdentifyOptions& options, bool second)
    : logs_(logs),
      spec_(spec),
      options_(options),
      second_(second),
      model_(*spec.model),
      params_(model_.Parameters()),
      solver_(logs, spec, options),
      full_settings_{options.max_iterations, options.function_tolerance,
                     options.abandon_after_iterations},
      reasons_(logs.size()) {
  result_.model = spec.model;
  for (size_t l = 0; l < logs.size(); ++l)
    kinds_.push_back(ChooseInitialState(logs[l], options.initial_state, &reasons_[l]));
  const size_t P = params_.size();
  given_.resize(P);
  values_.resize(P);
  for (size_t i = 0; i < P; ++i) {
    given_[i] = spec.physical[i].HasValue();
    values_[i] = given_[i] ? spec.physical[i].value : params_[i].default_value;
  }
  start_values_ = solver_.ClampedDefaultStart(given_, values_, kinds_.front());
  any_free_ = std::any_of(spec.physical.begin(), spec.physical.end(),
                          [](const ParameterSetting& s) { return s.free; });
  all_given_ = std::all_of(given_.begin(), given_.end(), [](bool g) { return g; });
}

IdentifyResult GlobalSearch::Search() {
  const bool searchable =
      options_.screening_starts > 0 && any_free_ && !all_given_ && !spec_.model->StartIsGlobal();
  if (searchable) ProbeDefaultStart();
  if (searchable && !result_.search_skipped) Screen();
  FitQueuedStarts();
  Escalate();
  Regrid();
  SettleOnBest();
  RefineSteps();
  const std::vector<FreeCoordinate> free = Finish();
  if (result_.uncertainty.Reported() && (second_ || !SecondSearchFollows(options_, result_)))
    ProfileIntervalEnds(free);
  result_.wall_time_s = Seconds(solver_.start_time());
  return std::move(result_);
}

// Estimating the state at the first sample always fits at least as well, so such a run
// replaces one of another kind only when its cost is clearly lower (as in the screening).
double GlobalSearch::CostToBeat(const std::vector<InitialStateKind>& kind) const {
  if (!best_) return double(INFINITY);
  const bool estimates = kind.front() == InitialStateKind::kEstimate;
  const bool best_estimates = best_kinds_.front() == InitialStateKind::kEstimate;
  const double factor = estimates == best_estimates ? 1.0 : estimates ? 0.64 : 1.0 / 0.64;
  return factor * best_->summary.final_cost;
}

// Solves a start fully and keeps it if it beats the best.
void GlobalSearch::FitStart(const Start& start, int s, const SolveSettings& settings) {
  std::unique_ptr<Run> run =
      solver_.Solve(solver_.full(), start.kinds, start.physical, start.nuisance, settings, s,
                    starts_, CostToBeat(start.kinds));
  result_.total_iterations += run->iterations();
  if (run->usable() && run->summary.final_cost < CostToBeat(start.kinds)) {
    best_ = std::move(run);
    best_kinds_ = start.kinds;
    result_.best_start = s;
  }
}

// The default start's fit before the search: iterations at most (the thesis triangle and the
// PI log converge in 10 and 8; a start that needs more is rarely in the right basin).
constexpr int kProbeIterations = 30;

// The default start is fitted first whenever a global search could follow (at most
// kProbeIterations): a fit whose residual is white noise at the noise level leaves nothing
// for another start to find (ResidualIsWhiteNoise), so the search is skipped. A converged fit
// that is not white stays one of the full fits when the search keeps the initial-state kind
// (the search does not fit the default start again); any other is dropped, and the search
// runs as without it.
void GlobalSearch::ProbeDefaultStart() {
  const SolveSettings probe{std::min(options_.max_iterations, kProbeIterations),
                            options_.function_tolerance, 0};
  starts_ = 1;
  FitStart({start_values_, solver_.NuisanceStart(kinds_, start_values_), kinds_}, 0, probe);
  std::vector<LogFit> fits;
  try {
    if (best_) fits = solver_.ScoreLogs(*best_, best_kinds_);
  } catch (const InvalidArgument&) {
    fits.clear();
  }
  const bool converged = best_ && best_->summary.termination_type == ceres::CONVERGENCE;
  const bool white = !fits.empty() && ResidualIsWhiteNoise(fits);
  if (!options_.always_search && !fits.empty() &&
      (white || solver_.LeavesWhiteNoise(*best_, best_kinds_))) {
    result_.search_skipped = true;
    for (size_t l = 0; l < logs_.size(); ++l) {
      std::ostringstream why;
      why.precision(3);
      if (white)
        why << "; no global search: the default start's fit leaves a residual like white noise "
               "(RMSE "
            << RmseOverNoise(fits) << " x the noise estimated from it, lag-1 correlation "
            << fits[l].residual_lag1 << ")";
      else
        why << "; no global search: the default start's fit leaves only the noise of its noise "
               "model (the top of the band attenuated, as by an anti-alias or decimation filter, "
               "and no structure in the misfit test)";
      reasons_[l] += why.str();
    }
    if (!converged) {  // white within the probe's iterations: polished to convergence
      ++starts_;
      FitStart({solver_.PhysicalValues(*best_), best_->nuisance, best_kinds_}, 1, full_settings_);
    }
  } else if (converged) {
    probe_kept_ = true;
  } else {
    DropProbe();
  }
}

// The probe is no full fit, only the answer when no start of the search is usable.
void GlobalSearch::DropProbe() {
  dropped_probe_ = std::move(best_);
  dropped_probe_kinds_ = best_kinds_;
  result_.best_start = -1;
  probe_kept_ = false;
}

// Full fits after the screening of starts: the best screened starts of the chosen initial-state
// kind (the second often lies in another basin when the first is a local minimum).
constexpr size_t kScreenedFits = 2;
// The screening: iterations per start. (Successive halving, 3 iterations for every start and 5
// more for the 3 best of each initial-state kind, is 1.7x cheaper on the thesis triangle but
// lost two cases of the generated-truth suite, 20 and 47, to delay-pole minima.)
constexpr int kScreeningIterations = 8;
// RK4 step of the screening times the fastest pole.
constexpr double kScreeningStability = 2.0;

// Global search: the default start and screening_starts draws, each solved briefly on a
// decimated copy of the logs (at most ~2000 samples each); under auto, every one of them
// again with the state at the first sample estimated. The best kind, then its best
// kScreenedFits starts get the full fit.
void GlobalSearch::Screen() {
  size_t longest = 0;
  for (const StageLog& log : logs_) longest = std::max(longest, log.size());
  const size_t stride = std::max<size_t>(1, longest / 2000);
  LogSet coarse = solver_.MakeLogSet(stride);
  // Screening ranks basins and needs no accuracy: RK4 steps up to kScreeningStability /
  // |fastest pole| (stable to 2.78) take a quarter of the steps where a fast pole, not the
  // sample rate, sets the step (the PI log: 800 rad/s at 200 Hz).
  coarse.model.stability_fraction = std::max(coarse.model.stability_fraction, kScreeningStability);
  const SolveSettings screen_settings{kScreeningIterations, 1e-5, 0};
  std::mt19937_64 rng(options_.seed ^ 0x5ca1ab1e5eedull);
  const Candidates candidates = DrawCandidates(rng, stride);
  std::vector<std::vector<InitialStateKind>> kind_sets = {kinds_};
  if (options_.initial_state == InitialStateChoice::kAuto)
    kind_sets.push_back(std::vector<InitialStateKind>(logs_.size(), InitialStateKind::kEstimate));
  std::vector<Screened> screened;
  std::vector<double> best_of_set(kind_sets.size(), INFINITY);
  auto screen = [&](size_t k, size_t c, const std::vector<std::vector<double>>& nuisance) {
    const auto run =
        solver_.Solve(coarse, kind_sets[k], candidates.physical[c], nuisance, screen_settings,
                      int(c), int(candidates.physical.size()), INFINITY);
    result_.screening_iterations += run->iterations();
    ++result_.screened;
    if (!run->usable()) return;
    Start reached{solver_.PhysicalValues(*run), run->nuisance, kind_sets[k]};
    screened.push_back({run->summary.final_cost, k, c, std::move(reached)});
    best_of_set[k] = std::min(best_of_set[k], run->summary.final_cost);
  };
  // A free delay trades off against the fast pole (a local minimum in m/k from a start at
  // delay 0), so the draws also start the delay at 0-4 sample intervals.
  std::vector<std::vector<std::vector<double>>> nuisance(
      candidates.physical.size(), solver_.NuisanceStart(kinds_, start_values_));
  std::uniform_real_distribution<double> samples(0.0, 4.0);
  const bool draw_delay = spec_.nuisance[kDelay].free && !spec_.nuisance[kDelay].HasValue();
  for (size_t c = 1; c < candidates.physical.size() && draw_delay; ++c)
    for (size_t l = 0; l < logs_.size(); ++l)
      nuisance[c][l][kDelay] = samples(rng) * logs_[l].MedianInterval_s() / kNuisanceUnit[kDelay];
  for (size_t c = 0; c < candidates.physical.size(); ++c) screen(0, c, nuisance[c]);
  if (kind_sets.size() > 1) {
    const auto estimated_start =
        solver_.NuisanceStart(kind_sets[1], start_values_);  // simulates every log once
    for (size_t c = 0; c < candidates.physical.size(); ++c) {
      auto estimated = estimated_start;
      for (size_t l = 0; l < logs_.size(); ++l) estimated[l][kDelay] = nuisance[c][l][kDelay];
      screen(1, c, estimated);
    }
  }
  const size_t chosen = ChooseScreenedKind(kind_sets, best_of_set);
  QueueScreenedStarts(std::move(screened), chosen, candidates, kind_sets);
}

// The default start and screening_starts draws around it. Under auto, a log may also be a
// window cut from a longer run: the default start for a log whose first state is unknown joins
// the candidates, with half as many draws around it as around the first.
GlobalSearch::Candidates GlobalSearch::DrawCandidates(std::mt19937_64& rng, size_t stride) {
  Candidates candidates{{start_values_}};
  std::vector<std::vector<double>> centres = {start_values_};
  if (options_.initial_state == InitialStateChoice::kAuto &&
      kinds_.front() != InitialStateKind::kEstimate) {
    const std::vector<double> window_start =
        solver_.ClampedDefaultStart(given_, values_, InitialStateKind::kEstimate);
    if (window_start != start_values_) {
      candidates.window = candidates.physical.size();
      candidates.physical.push_back(window_start);
      centres.push_back(window_start);
    }
  }
  for (size_t c = 0; c < centres.size(); ++c)
    for (int s = 0; s < (c == 0 ? options_.screening_starts : options_.screening_starts / 2); ++s)
      candidates.physical.push_back(
          solver_.Draw(rng, solver_.nyquist_rad_per_s() / double(stride), centres[c]));
  return candidates;
}

// Estimating the state at the first sample always fits at least as well; it is chosen only
// when it explains the log clearly better (RMSE lower by a fifth), as for a window cut
// mid-motion from a longer run. Returns the chosen kind set.
size_t GlobalSearch::ChooseScreenedKind(const std::vector<std::vector<InitialStateKind>>& kind_sets,
                                        const std::vector<double>& best_of_set) {
  size_t chosen = 0;
  if (kind_sets.size() > 1 && best_of_set[1] < 0.64 * best_of_set[0]) {
    chosen = 1;
    kinds_ = kind_sets[1];
    // The search chose the other kind: the probe is only the fallback.
    if (probe_kept_) DropProbe();
  }
  if (kind_sets.size() > 1) {
    std::ostringstream why;
    why.precision(3);
    why << "; the screening fits with the state at the first sample estimated reach "
        << std::sqrt(best_of_set[1] / best_of_set[0]) << " times the RMSE of "
        << InitialStateKindName(kind_sets[0].front())
        << (chosen ? ", so it is estimated (a window cut from a longer run)"
                   : ", no clear gain, so it is not estimated");
    for (size_t l = 0; l < logs_.size(); ++l) reasons_[l] += why.str();
  }
  return chosen;
}

// The best kScreenedFits screened starts of the chosen kind set are queued for the full fit,
// the others kept in reserve for the escalation, best first.
void GlobalSearch::QueueScreenedStarts(
    std::vector<Screened> screened, size_t chosen, const Candidates& candidates,
    const std::vector<std::vector<InitialStateKind>>& kind_sets) {
  std::stable_sort(screened.begin(), screened.end(),
                   [](const Screened& a, const Screened& b) { return a.cost < b.cost; });
  size_t chosen_fits = 0;
  bool window_fitted = false;
  for (const Screened& s : screened) {
    const bool full_fit = s.kind_set == chosen && chosen_fits < kScreenedFits;
    chosen_fits += full_fit;
    if (probe_kept_ && s.kind_set == 0 && s.candidate == 0) continue;  // fitted already
    window_fitted |= full_fit && s.kind_set == 1 && s.candidate == candidates.window;
    (full_fit ? full_starts_ : reserve_).push_back(s.start);
  }
  // A window's default start gets its full fit as the log's default start does, unless its
  // screened copy already has one (that copy, 8 iterations on the decimated log, may rank
  // below a local minimum's: seed 2's case 44, whose second search found the right fit from
  // the start itself).
  if (chosen == 1 && candidates.window > 0 && !window_fitted) {
    const std::vector<double>& window_start = candidates.physical[candidates.window];
    full_starts_.push_back(
        {window_start, solver_.NuisanceStart(kind_sets[1], window_start), kind_sets[1]});
  }
}

void GlobalSearch::FitQueuedStarts() {
  // Nothing else to fit: the default start, or the dropped probe carried on from where it stopped.
  if (full_starts_.empty() && !best_)
    full_starts_.push_back(
        dropped_probe_
            ? Start{solver_.PhysicalValues(*dropped_probe_), dropped_probe_->nuisance,
                    dropped_probe_kinds_}
            : Start{start_values_, solver_.NuisanceStart(kinds_, start_values_), kinds_});
  // Explicit multi-start: further full fits from draws around the default start.
  std::mt19937_64 rng(options_.seed);
  for (int s = 0; s < options_.multistart; ++s)
    full_starts_.push_back({solver_.Draw(rng, solver_.nyquist_rad_per_s(), start_values_),
                            solver_.NuisanceStart(kinds_, start_values_), kinds_});
  const int fitted = starts_;
  starts_ += static_cast<int>(full_starts_.size());
  for (size_t s = 0; s < full_starts_.size(); ++s)
    FitStart(full_starts_[s], fitted + static_cast<int>(s), full_settings_);
}

// Full fits of next(i), i < count (a start, or none), until one becomes the best and leaves
// white noise; returns how many ran.
int GlobalSearch::FitUntilExplained(size_t count, const SolveSettings& settings,
                                    const std::function<std::optional<Start>(size_t)>& next) {
  int ran = 0;
  for (size_t i = 0; i < count; ++i) {
    const std::optional<Start> start = next(i);
    if (!start) continue;
    ++ran;
    FitStart(*start, starts_++, settings);
    if (result_.best_start == starts_ - 1 && solver_.LeavesWhiteNoise(*best_, best_kinds_)) break;
  }
  return ran;
}

// The escalation after a fit that does not explain the log: at most this many further full
// fits from the screening's reserve, each abandoned after this many iterations when it heads
// for no better minimum.
constexpr size_t kEscalationFits = 4;
constexpr int kEscalationPatience = 6;
constexpr int kEscalationIterations = 60;

// Escalation (docs/identify.md, "Global search"): a best fit that does not leave white noise is
// a local minimum or a model that does not describe the log; no usable fit at all means the
// full log cannot simulate the best screened starts' fastest poles (the screening's longer RK4
// steps allowed them). The next screened starts, of either initial-state kind, then get full
// fits too (abandoned when they head for no better minimum), until one leaves white noise or
// kEscalationFits more have run.
void GlobalSearch::Escalate() {
  if (reserve_.empty() || (best_ && solver_.LeavesWhiteNoise(*best_, best_kinds_))) return;
  const SolveSettings escalation{
      std::min(options_.max_iterations, kEscalationIterations), options_.function_tolerance,
      options_.abandon_after_iterations > 0 ? options_.abandon_after_iterations
                                            : kEscalationPatience,
      1.0};
  result_.escalated =
      FitUntilExplained(std::min(reserve_.size(), kEscalationFits), escalation,
                        [&](size_t i) { return std::optional<Start>(reserve_[i]); });
}

// Re-gridding (docs/identify.md, "Global search"): a window whose best fit does not leave white
// noise has often found one part of the model (the mechanics, or the loop) and not the other.
// The default start's grid then runs again for each of the model's start groups, with the
// other groups held at the best fit's values, and each start it finds gets a full fit.
void GlobalSearch::Regrid() {
  const bool windows = std::all_of(best_kinds_.begin(), best_kinds_.end(), [](InitialStateKind k) {
    return k == InitialStateKind::kEstimate;
  });
  if (!(best_ && windows && any_free_ && !all_given_ &&
        !solver_.LeavesWhiteNoise(*best_, best_kinds_)))
    return;
  const std::vector<double> local = solver_.PhysicalValues(*best_);
  const std::vector<std::vector<std::string>> groups = model_.StartGroups();
  result_.regridded =
      FitUntilExplained(groups.size(), full_settings_, [&](size_t g) -> std::optional<Start> {
        std::vector<bool> held = given_;
        std::vector<double> at = values_;
        for (size_t i = 0; i < params_.size(); ++i)
          if (spec_.physical[i].free &&
              std::find(groups[g].begin(), groups[g].end(), params_[i].name) == groups[g].end()) {
            held[i] = true;
            at[i] = local[i];
          }
        std::vector<double> start;
        try {
          start = solver_.ClampedDefaultStart(held, at, best_kinds_.front());
        } catch (const InvalidArgument&) {
          return std::nullopt;  // no grid point simulates the log: nothing to restart from
        }
        return Start{start, solver_.NuisanceStart(best_kinds_, start), best_kinds_};
      });
}

// The best full fit, or the dropped probe when no full fit was usable; its initial-state kinds
// are the fit's.
void GlobalSearch::SettleOnBest() {
  result_.starts = starts_;
  if (!best_ && dropped_probe_) {
    best_ = std::move(dropped_probe_);
    best_kinds_ = dropped_probe_kinds_;
    result_.best_start = 0;
  }
  if (!best_)
    throw InvalidArgument(
        "identify: no start gave a usable fit (the model diverged or could not be evaluated "
        "at every start); give start values with --start or --spec, or bounds");
  if (best_kinds_ != kinds_) {
    for (size_t l = 0; l < logs_.size(); ++l)
      reasons_[l] += "; the full fits reached a clearly lower cost with " +
                     InitialStateKindName(best_kinds_[l]) + ", which is used";
    kinds_ = best_kinds_;
  }
}

}  // namespace pzt::identify::detail
