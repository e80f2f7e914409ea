// StartSolver's check of a fit's residual (start_solver.hpp): the noise models, the sandwich's
// J' Sigma J and the misfit test's sums, the Jacobian's rows streamed through ResidualSums.

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pzt/core/errors.hpp"
#include "pzt/identify/diagnostics.hpp"
#include "pzt/identify/uncertainty.hpp"
#include "start_solver.hpp"

namespace pzt::identify::detail {

namespace {

// A reduced cost's sample rows, the free coordinates' columns picked out (zero for another
// log's nuisance), into a log's ResidualSums from sample `first` on.
class FreeColumns final : public SampleRows {
 public:
  FreeColumns(std::vector<int> columns, size_t first, ResidualSums* sums)
      : columns_(std::move(columns)), first_(first), row_(columns_.size()), sums_(sums) {}
  void Add(size_t i, const double* jacobian_row, int) override {
    if (i < first_) return;
    for (size_t j = 0; j < columns_.size(); ++j)
      row_[j] = columns_[j] >= 0 ? jacobian_row[columns_[j]] : 0.0;
    sums_->Add(row_.data());
  }

 private:
  std::vector<int> columns_;
  size_t first_;
  std::vector<double> row_;
  ResidualSums* sums_;
};

}  // namespace

bool StartSolver::StreamJacobian(const Run& run, size_t l, InitialStateKind kind,
                                 const std::vector<FreeCoordinate>& free, size_t first,
                                 ResidualSums* sums) const {
  std::vector<int> columns;  // in the cost's row: the model's parameters, then log l's nuisance
  for (const FreeCoordinate& f : free)
    columns.push_back(f.block == run.physical.data()      ? f.index
                      : f.block == run.nuisance[l].data() ? int(P_) + f.index
                                                          : -1);
  FreeColumns rows(std::move(columns), first, sums);
  LogCostSpec spec = CostSpec(*run.set, l, kind, true);
  spec.rows = &rows;
  const std::unique_ptr<ceres::CostFunction> cost(model_.MakeCost(spec));
  std::vector<double> residuals(size_t(cost->num_residuals()));
  std::vector<std::vector<double>> jacobian;
  std::vector<double*> jacobian_blocks;
  for (const int32_t size : cost->parameter_block_sizes()) {
    jacobian.emplace_back(residuals.size() * size_t(size));
    jacobian_blocks.push_back(jacobian.back().data());
  }
  const double* parameters[] = {run.physical.data(), run.nuisance[l].data()};
  return cost->Evaluate(parameters, residuals.data(), jacobian_blocks.data());
}

const ResidualCheck& StartSolver::CheckResidual(
    Run& run, const std::vector<FreeCoordinate>& free, const std::vector<LogFit>& fits,
    const std::vector<std::vector<double>>& predictions) const {
  std::vector<InitialStateKind> kind;
  for (const LogFit& f : fits) kind.push_back(f.initial_state);
  if (run.check && run.check_kinds == kind) return *run.check;
  auto check = std::make_unique<ResidualCheck>();
  const auto keep = [&]() -> const ResidualCheck& {
    run.check = std::move(check);
    run.check_kinds = kind;
    return *run.check;
  };
  std::vector<size_t> first_row;
  for (size_t l = 0; l < logs_.size(); ++l)
    first_row.push_back(logs_[l].size() - fits[l].fitted_samples);
  // A robust loss's problem is per sample: its residual and Jacobian rows are Ceres' (with the
  // loss's weights). A reduced one has a few rows: the cost is evaluated again, its sample rows
  // streamed, the residual the predictions'.
  std::vector<BlockEvaluation> blocks;
  if (loss_) try {
      blocks = EvaluateBlocks(*run.problem, free, first_row);
    } catch (const std::runtime_error&) {
      return keep();
    }
  std::vector<bool> physical;
  for (const FreeCoordinate& c : free) physical.push_back(c.block == run.physical.data());
  const bool robust = options_.loss != LossKind::kNone;
  check->meat = Eigen::MatrixXd::Zero(long(free.size()), long(free.size()));
  std::vector<MisfitSums> misfit;
  std::vector<std::vector<Eigen::MatrixXd>> lagged;  // per log, for the depletion
  std::vector<size_t> samples;
  for (size_t l = 0; l < logs_.size(); ++l) {
    const size_t first = first_row[l];
    std::vector<double> r;
    if (loss_) {
      r.assign(blocks[l].residual.data(), blocks[l].residual.data() + blocks[l].residual.size());
    } else {
      for (size_t i = first; i < logs_[l].size(); ++i)
        r.push_back((logs_[l].y_m[i] - predictions[l][i]) * kResidualPerMetre);
    }
    if (robust && !r.empty()) {
      std::vector<double> magnitude = r;
      for (double& v : magnitude) v = std::abs(v);
      std::nth_element(magnitude.begin(), magnitude.begin() + long(r.size() / 2), magnitude.end());
      const double clip = 3 * 1.4826 * magnitude[r.size() / 2];
      const double scale = options_.loss_scale_m * kResidualPerMetre;
      for (double& v : r) {
        check->down_weighted += std::abs(v) > scale;
        v = std::clamp(v, -clip, clip);
      }
    }
    ResidualSums sums(logs_[l].file, std::move(r), logs_[l].t_s.data() + first,
                      logs_[l].u_V.data() + first, predictions[l].data() + first,
                      1.0 / logs_[l].MedianInterval_s(), physical, robust);
    if (loss_) {
      for (Eigen::Index i = 0; i < blocks[l].jacobian.rows(); ++i) {
        const Eigen::VectorXd row = blocks[l].jacobian.row(i).transpose();
        sums.Add(row.data());
      }
    } else if (!StreamJacobian(run, l, kind[l], free, first, &sums)) {
      check = std::make_unique<ResidualCheck>();
      return keep();
    }
    check->noise.push_back(sums.noise());
    check->meat += sums.Meat();
    misfit.push_back(sums.Misfit());
    lagged.push_back(sums.LaggedGram());
    samples.push_back(logs_[l].size() - first);
  }
  // The noise the fit took out of the residuals along its Jacobian, put back (DepletionMeat):
  // the leverage is the whole fit's, (J' J)^-1 over every log.
  Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(check->meat.rows(), check->meat.cols());
  for (const auto& g : lagged) jtj += g.front();
  // (Scaled to unit diagonal first: the solver's coordinates differ in scale by orders.)
  Eigen::VectorXd scale = jtj.diagonal().cwiseSqrt();
  for (Eigen::Index i = 0; i < scale.size(); ++i) scale(i) = scale(i) > 0 ? 1 / scale(i) : 0.0;
  const Eigen::MatrixXd jtj_inverse =
      scale.asDiagonal() * PseudoInverse(scale.asDiagonal() * jtj * scale.asDiagonal()).first *
      scale.asDiagonal();
  for (size_t l = 0; l < lagged.size(); ++l)
    check->meat += DepletionMeat(check->noise[l], lagged[l], jtj_inverse, samples[l]);
  check->misfit = TestMisfit(misfit);
  check->evaluated = true;
  return keep();
}

bool StartSolver::LeavesWhiteNoise(Run& run, const std::vector<InitialStateKind>& kind) const {
  try {
    const RunScores& scores = Scored(run, kind);
    if (ResidualIsWhiteNoise(scores.fits)) return true;
    if (!TopsAttenuated(scores.fits)) return false;
    const ResidualCheck& check =
        CheckResidual(run, FreeCoordinates(run, kind), scores.fits, scores.predictions);
    return check.evaluated && !check.misfit.Fired();
  } catch (const InvalidArgument&) {
    return false;
  }
}

}  // namespace pzt::identify::detail
