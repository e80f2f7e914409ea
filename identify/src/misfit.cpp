#include "pzt/identify/misfit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

#include <Eigen/Dense>

#include "pzt/identify/residual_sums.hpp"
#include "pzt/identify/uncertainty.hpp"

namespace pzt::identify {

namespace {

// What each kind of structure is and what to do about it.
struct KindText {
  const char* kind;
  const char* what;
  const char* advice;
};
const KindText kKinds[] = {
    {"slow", "slow structure, drift- or thermal-like",
     "try --free drift, or let the sensor and stage warm up before logging"},
    {"creep", "creep-like structure (the output moves on after the input changes)",
     "the model has no creep, and the parameters absorb it: excite faster, fit shorter logs, or "
     "subtract the creep first"},
    {"delay", "delay-like structure (the residual follows the prediction's derivative)",
     "try --free delay"},
    {"input",
     "structure in the input and the prediction (a local minimum, or dynamics or "
     "hysteresis the model lacks)",
     "try --multistart 10, other terms (--free delay, --free drift, --initial-state), or a "
     "longer log"},
    {"combined", "structure spread over the families at once (slow, creep-like, delay-like, input)",
     "try --multistart 10, --free drift, --free delay, or a model with the missing effect"},
    {"outliers", "outliers (samples beyond 6 robust standard deviations of the whitened residual)",
     "try --loss huber with --loss-scale about 3 times the noise"},
};

const KindText& Text(const std::string& kind) {
  for (const KindText& k : kKinds)
    if (kind == k.kind) return k;
  return kKinds[3];
}

// The whitened least-squares problem of one log from its Gram matrix G of [J X r] (misfit.hpp,
// MisfitSums): J the fit's Jacobian, e0 the whitened residual with J projected out.
struct WhitenedProblem {
  const Eigen::MatrixXd& g;
  std::vector<int> jacobian;  // J's columns in g
  int residual;               // r's
  Eigen::MatrixXd jw_cov;     // (J'J)^+
  int jw_rank;
  Eigen::VectorXd g_jr, projection;  // J'r, and (J'J)^+ J'r
  double e0e0;                       // e0'e0
  WhitenedProblem(const Eigen::MatrixXd& gram, int columns)
      : g(gram), residual(static_cast<int>(gram.cols()) - 1) {
    for (int k = 0; k < columns; ++k) jacobian.push_back(k);
    const Eigen::MatrixXd gjj = g(jacobian, jacobian);
    std::tie(jw_cov, jw_rank) = PseudoInverse(gjj);
    g_jr = g(jacobian, residual);
    projection = jw_cov * g_jr;
    e0e0 = g(residual, residual) - 2 * projection.dot(g_jr) + projection.dot(gjj * projection);
  }
};

// One family's test in the whitened problem: the chi-square of adding its columns xw to the
// Jacobian, and the largest shift of a model parameter it brings, in the parameter's standard
// errors with the family estimated. From the Gram matrix: xr = xw - J b (b = J^+ xw) is the part
// of the family J does not explain.
struct FamilyTest {
  double chi2 = 0, shift = 0;
  int rank = 0;
};
FamilyTest TestFamily(const WhitenedProblem& w, const std::vector<int>& family, double sigma2,
                      const std::vector<bool>& physical) {
  const Eigen::MatrixXd gjx = w.g(w.jacobian, family), gjj = w.g(w.jacobian, w.jacobian);
  const Eigen::MatrixXd b = w.jw_cov * gjx;  // xw on the Jacobian
  const Eigen::MatrixXd xr_xr =
      w.g(family, family) - gjx.transpose() * b - b.transpose() * gjx + b.transpose() * gjj * b;
  const Eigen::VectorXd xr_e0 = Eigen::VectorXd(w.g(family, w.residual)) -
                                gjx.transpose() * w.projection - b.transpose() * w.g_jr +
                                b.transpose() * (gjj * w.projection);
  const auto [gram_inverse, rank] = PseudoInverse(0.5 * (xr_xr + xr_xr.transpose()));
  const Eigen::VectorXd beta = gram_inverse * xr_e0;
  FamilyTest t;
  t.rank = rank;
  t.chi2 = xr_e0.dot(beta) / sigma2;
  // Frisch-Waugh: with the family in the fit, the parameters move by -b beta, and their
  // covariance grows by b Var(beta) b'.
  const Eigen::VectorXd shift = b * beta;
  const Eigen::MatrixXd cov = sigma2 * (w.jw_cov + b * gram_inverse * b.transpose());
  for (Eigen::Index i = 0; i < shift.size(); ++i)
    if (i < Eigen::Index(physical.size()) && physical[i] && cov(i, i) > 0)
      t.shift = std::max(t.shift, std::abs(shift(i)) / std::sqrt(cov(i, i)));
  return t;
}

// Columns first .. first + count - 1 of the regressors, after the Jacobian's p.
std::vector<int> Columns(int p, int first, int count) {
  std::vector<int> c;
  for (int k = 0; k < count; ++k) c.push_back(p + first + k);
  return c;
}

}  // namespace

double ChiSquareQuantile(int dof, double alpha) {
  const double k = std::max(dof, 1), z = NormalQuantile(1 - alpha);
  const double c = 2.0 / (9.0 * k);
  return k * std::pow(1 - c + z * std::sqrt(c), 3);
}

bool MisfitReport::Fired() const {
  return std::any_of(findings.begin(), findings.end(),
                     [](const MisfitFinding& f) { return f.fired; });
}

std::string MisfitReport::Describe() const {
  std::string text;
  for (const MisfitFinding& f : findings) {
    if (!f.fired) continue;
    const KindText& k = Text(f.kind);
    char line[600];
    if (f.kind == "outliers")
      std::snprintf(line, sizeof line, "%s: %s, %.0f samples (%s)", f.log.c_str(), k.what,
                    f.statistic, k.advice);
    else
      std::snprintf(line, sizeof line,
                    "%s: %s (chi^2 %.3g on %d dof, critical %.3g; with it in the fit a parameter "
                    "would move by %.3g standard errors): %s",
                    f.log.c_str(), k.what, f.statistic, f.dof, f.threshold, f.parameter_shift,
                    k.advice);
    text += (text.empty() ? "" : "; ") + std::string(line);
  }
  return text;
}

MisfitReport TestMisfit(const std::vector<MisfitSums>& logs) {
  MisfitReport report;
  for (const MisfitSums& in : logs) {
    if (!in.tested) continue;
    const int p = static_cast<int>(in.physical.size());
    const WhitenedProblem w(in.gram, p);
    const std::vector<FamilyColumns>& families = MisfitFamilies();
    const double alpha = kMisfitLevel / double(families.size() + 2);  // and combined, outliers
    // The residual variance under the widest alternative (all families at once), so that
    // structure in one family does not inflate another's statistic.
    const std::vector<int> all = Columns(p, 0, kFamilyColumns);
    const FamilyTest widest = TestFamily(w, all, 1.0, in.physical);
    const double dof = in.rows - double(w.jw_rank) - double(widest.rank);
    const double sigma2 = std::max(w.e0e0 - widest.chi2, 1e-300) / std::max(dof, 1.0);
    // Slow and creep-like structure is judged against the noise at the neighbouring low
    // frequencies (cosines of 4 to 24 half-periods over the log, beyond what the families
    // explain), where 1/f noise the noise model cannot resolve is about as strong: slow
    // wander of that size is noise, not drift or creep.
    const FamilyTest with_cosines =
        TestFamily(w, Columns(p, 0, kFamilyColumns + kCosineColumns), 1.0, in.physical);
    const int cosine_rank = std::max(with_cosines.rank - widest.rank, 1);
    const double low_sigma2 =
        std::max(sigma2, (with_cosines.chi2 - widest.chi2) / double(cosine_rank));
    auto finding = [&](const std::string& kind, const std::vector<int>& columns, double s2) {
      const FamilyTest t = TestFamily(w, columns, s2, in.physical);
      MisfitFinding f{in.log, kind, t.chi2, t.rank, ChiSquareQuantile(t.rank, alpha), false};
      f.parameter_shift = t.shift;
      f.fired = t.rank > 0 && f.statistic > f.threshold && t.shift > kMaxShift;
      report.findings.push_back(f);
    };
    for (const FamilyColumns& f : families)
      finding(f.kind, Columns(p, f.first, f.count),
              f.kind == "slow" || f.kind == "creep" ? low_sigma2 : sigma2);
    finding("combined", all, low_sigma2);
    const double needed = std::max(3.0, 1e-4 * in.rows);
    report.findings.push_back(
        {in.log, "outliers", in.outliers, 0, needed, !in.robust_loss && in.outliers >= needed});
  }
  return report;
}

MisfitReport TestMisfit(const std::vector<MisfitInput>& logs) {
  std::vector<MisfitSums> sums;
  for (const MisfitInput& in : logs) {
    const Eigen::VectorXd& r = *in.residual;
    ResidualSums s(in.log, std::vector<double>(r.data(), r.data() + r.size()), in.t_s.data(),
                   in.u.data(), in.prediction.data(), in.noise.rate_Hz, in.physical,
                   in.robust_loss);
    for (Eigen::Index i = 0; i < in.jacobian->rows(); ++i) {
      const Eigen::VectorXd row = in.jacobian->row(i).transpose();
      s.Add(row.data());
    }
    sums.push_back(s.Misfit());
  }
  return TestMisfit(sums);
}

}  // namespace pzt::identify
