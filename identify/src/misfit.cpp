#include "pzt/identify/misfit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Dense>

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

// Columns scaled to unit RMS (a constant column stays 0).
void Normalise(Eigen::MatrixXd* x) {
  for (Eigen::Index j = 0; j < x->cols(); ++j) {
    const double rms = x->col(j).norm() / std::sqrt(double(std::max<Eigen::Index>(x->rows(), 1)));
    if (rms > 0) x->col(j) /= rms;
  }
}

// The regressor families of one log, rows as the input's.
std::vector<std::pair<std::string, Eigen::MatrixXd>> Families(const MisfitInput& in) {
  const Eigen::Index n = static_cast<Eigen::Index>(in.t_s.size());
  const double t0 = in.t_s.front(), span = std::max(in.t_s.back() - t0, 1e-300);
  Eigen::MatrixXd slow(n, 3), creep(n, 3), delay(n, 2), input(n, 4);
  double ymean = 0, umean = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    ymean += in.prediction[i] / double(n);
    umean += in.u[i] / double(n);
  }
  const double taus[] = {0.01, 0.1, 1.0};
  double low[3] = {in.prediction[0], in.prediction[0], in.prediction[0]};
  for (Eigen::Index i = 0; i < n; ++i) {
    const double s = 2 * (in.t_s[i] - t0) / span - 1;  // Legendre polynomials on [-1, 1]
    slow(i, 0) = s;
    slow(i, 1) = 0.5 * (3 * s * s - 1);
    slow(i, 2) = 0.5 * (5 * s * s * s - 3 * s);
    const double dt = i > 0 ? in.t_s[i] - in.t_s[i - 1] : 0.0;
    for (int k = 0; k < 3; ++k) {
      low[k] += (1 - std::exp(-dt / taus[k])) * (in.prediction[i] - low[k]);
      creep(i, k) = in.prediction[i] - low[k];
    }
    const Eigen::Index a = std::max<Eigen::Index>(i - 1, 0), b = std::min(i + 1, n - 1);
    const double slope_ab = (in.prediction[b] - in.prediction[a]) / (in.t_s[b] - in.t_s[a]);
    delay(i, 0) = slope_ab;
    const double y = in.prediction[i] - ymean, u = in.u[i] - umean;
    input(i, 0) = u * u;
    input(i, 1) = u * u * u;
    input(i, 2) = y * y;
    input(i, 3) = y * y * y;
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index a = std::max<Eigen::Index>(i - 1, 0), b = std::min(i + 1, n - 1);
    delay(i, 1) = (delay(b, 0) - delay(a, 0)) / (in.t_s[b] - in.t_s[a]);
  }
  std::vector<std::pair<std::string, Eigen::MatrixXd>> families = {
      {"slow", slow}, {"creep", creep}, {"delay", delay}, {"input", input}};
  for (auto& f : families) Normalise(&f.second);
  return families;
}

// Cosines of 4 to 24 half-periods over the log's span.
Eigen::MatrixXd LowCosines(const MisfitInput& in) {
  const Eigen::Index n = static_cast<Eigen::Index>(in.t_s.size());
  const double t0 = in.t_s.front(), span = std::max(in.t_s.back() - t0, 1e-300);
  Eigen::MatrixXd x(n, 21);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int k = 4; k <= 24; ++k) x(i, k - 4) = std::cos(M_PI * k * (in.t_s[i] - t0) / span);
  return x;
}

// The pseudo-inverse of a symmetric positive semi-definite matrix (eigenvalues below 1e-9 of
// the largest dropped), and its rank.
std::pair<Eigen::MatrixXd, int> PseudoInverse(const Eigen::MatrixXd& gram) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
  const double top = gram.size() ? eig.eigenvalues().maxCoeff() : 0.0;
  Eigen::VectorXd inverse = Eigen::VectorXd::Zero(gram.cols());
  int rank = 0;
  for (Eigen::Index k = 0; k < gram.cols(); ++k)
    if (eig.eigenvalues()(k) > 1e-9 * top) {
      inverse(k) = 1.0 / eig.eigenvalues()(k);
      ++rank;
    }
  return {eig.eigenvectors() * inverse.asDiagonal() * eig.eigenvectors().transpose(), rank};
}

// One family's test in the whitened problem: the chi-square of adding it to the Jacobian jw
// (e0: the whitened residual with jw projected out), and the largest shift of a model
// parameter it brings, in the parameter's standard errors with the family estimated.
struct FamilyTest {
  double chi2 = 0, shift = 0;
  int rank = 0;
};
FamilyTest TestFamily(const Eigen::MatrixXd& jw, const Eigen::MatrixXd& jw_pinv,
                      const Eigen::MatrixXd& jw_cov, const Eigen::MatrixXd& xw,
                      const Eigen::VectorXd& e0, double sigma2, const std::vector<bool>& physical) {
  const Eigen::MatrixXd b = jw_pinv * xw;  // xw on the Jacobian
  const Eigen::MatrixXd xr = xw - jw * b;  // ... and the part it does not explain
  const auto [gram_inverse, rank] = PseudoInverse(xr.transpose() * xr);
  const Eigen::VectorXd beta = gram_inverse * (xr.transpose() * e0);
  FamilyTest t;
  t.rank = rank;
  t.chi2 = e0.dot(xr * beta) / sigma2;
  // Frisch-Waugh: with the family in the fit, the parameters move by -b beta, and their
  // covariance grows by b Var(beta) b'.
  const Eigen::VectorXd shift = b * beta;
  const Eigen::MatrixXd cov = sigma2 * (jw_cov + b * gram_inverse * b.transpose());
  for (Eigen::Index i = 0; i < shift.size(); ++i)
    if (i < Eigen::Index(physical.size()) && physical[i] && cov(i, i) > 0)
      t.shift = std::max(t.shift, std::abs(shift(i)) / std::sqrt(cov(i, i)));
  return t;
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

namespace {

// The columns of the matrices side by side.
Eigen::MatrixXd SideBySide(const std::vector<Eigen::MatrixXd>& parts) {
  Eigen::Index columns = 0;
  for (const Eigen::MatrixXd& m : parts) columns += m.cols();
  Eigen::MatrixXd out(parts.empty() ? 0 : parts.front().rows(), columns);
  Eigen::Index at = 0;
  for (const Eigen::MatrixXd& m : parts) {
    out.middleCols(at, m.cols()) = m;
    at += m.cols();
  }
  return out;
}

}  // namespace

MisfitReport TestMisfit(const std::vector<MisfitInput>& logs) {
  MisfitReport report;
  for (const MisfitInput& in : logs) {
    if (in.residual->size() < 100 || in.noise.source == "none") continue;
    const auto families = Families(in);
    std::vector<Eigen::MatrixXd> raw;
    for (const auto& f : families) raw.push_back(f.second);
    // The test's noise model is fitted to the residual without its least-squares part in the
    // families: the noise model of the intervals takes all of the residual for noise, and
    // would take large creep or drift for low-frequency noise and explain it away.
    const Eigen::MatrixXd raw_all = SideBySide(raw);
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(raw_all);
    const Eigen::VectorXd rest = *in.residual - raw_all * qr.solve(*in.residual);
    const NoiseModel noise = FitNoiseModel(
        std::vector<double>(rest.data(), rest.data() + rest.size()), in.noise.rate_Hz);
    const Eigen::Index n = in.residual->size() - noise.order();  // whitened rows with every lag
    const double alpha = kMisfitLevel / double(families.size() + 2);  // and combined, outliers
    const Eigen::MatrixXd jw = Whiten(noise, *in.jacobian).bottomRows(n);
    const Eigen::VectorXd ew = Whiten(noise, *in.residual).bottomRows(n);
    const auto [jw_cov, jw_rank] = PseudoInverse(jw.transpose() * jw);
    const Eigen::MatrixXd jw_pinv = jw_cov * jw.transpose();
    const Eigen::VectorXd e0 = ew - jw * (jw_pinv * ew);
    std::vector<Eigen::MatrixXd> whitened;
    for (const Eigen::MatrixXd& x : raw) whitened.push_back(Whiten(noise, x).bottomRows(n));
    // The residual variance under the widest alternative (all families at once), so that
    // structure in one family does not inflate another's statistic.
    const Eigen::MatrixXd all = SideBySide(whitened);
    const FamilyTest widest = TestFamily(jw, jw_pinv, jw_cov, all, e0, 1.0, in.physical);
    const double dof = double(n) - double(jw_rank) - double(widest.rank);
    const double sigma2 = std::max(e0.squaredNorm() - widest.chi2, 1e-300) / std::max(dof, 1.0);
    // Slow and creep-like structure is judged against the noise at the neighbouring low
    // frequencies (cosines of 4 to 24 half-periods over the log, beyond what the families
    // explain), where 1/f noise the noise model cannot resolve is about as strong: slow
    // wander of that size is noise, not drift or creep.
    const FamilyTest with_cosines = TestFamily(
        jw, jw_pinv, jw_cov, SideBySide({all, Whiten(noise, LowCosines(in)).bottomRows(n)}), e0,
        1.0, in.physical);
    const int cosine_rank = std::max(with_cosines.rank - widest.rank, 1);
    const double low_sigma2 =
        std::max(sigma2, (with_cosines.chi2 - widest.chi2) / double(cosine_rank));
    for (size_t f = 0; f < families.size(); ++f) {
      const std::string& kind = families[f].first;
      const double s2 = kind == "slow" || kind == "creep" ? low_sigma2 : sigma2;
      const FamilyTest t = TestFamily(jw, jw_pinv, jw_cov, whitened[f], e0, s2, in.physical);
      MisfitFinding finding{in.log, kind, t.chi2, t.rank, ChiSquareQuantile(t.rank, alpha), false};
      finding.parameter_shift = t.shift;
      finding.fired = t.rank > 0 && finding.statistic > finding.threshold && t.shift > kMaxShift;
      report.findings.push_back(finding);
    }
    {
      const FamilyTest t = TestFamily(jw, jw_pinv, jw_cov, all, e0, low_sigma2, in.physical);
      MisfitFinding finding{in.log, "combined", t.chi2, t.rank, ChiSquareQuantile(t.rank, alpha),
                            false};
      finding.parameter_shift = t.shift;
      finding.fired = t.rank > 0 && finding.statistic > finding.threshold && t.shift > kMaxShift;
      report.findings.push_back(finding);
    }
    // Spikes: whitened residual samples beyond 6 robust standard deviations (a Gaussian
    // sample does so with probability 2e-9).
    std::vector<double> magnitude(ew.data(), ew.data() + n);
    for (double& v : magnitude) v = std::abs(v);
    std::vector<double> sorted = magnitude;
    std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
    const double robust_sigma = 1.4826 * sorted[n / 2];
    const double count = double(std::count_if(magnitude.begin(), magnitude.end(),
                                              [&](double v) { return v > 6 * robust_sigma; }));
    const double needed = std::max(3.0, 1e-4 * double(n));
    MisfitFinding outliers{in.log, "outliers", count,
                           0,      needed,     !in.robust_loss && count >= needed};
    report.findings.push_back(outliers);
  }
  return report;
}

}  // namespace pzt::identify
