#pragma once
// The piezo-stack stage with Bouc-Wen hysteresis (Low & Guo form, thesis eqs. 4.11-4.12):
//
//   m x'' + b x' + k x = k (d u - h)
//   h' = alpha d u' - beta |u'| |h|^(n-1) h - gamma u' |h|^n
//
// u applied voltage [V], x displacement [m], h hysteresis term [m].

#include <memory>
#include <string>
#include <vector>

#include "pzt/core/play_operator.hpp"

namespace pzt {

// Physical parameters. Templated so that Ceres can differentiate with respect to them; every
// default is the thesis' table 4.1.
template <typename T>
struct StageParameters {
  T m_kg = T(2.17);           // moving mass [kg]
  T b_Ns_per_m = T(4378.67);  // damping [N s/m]
  T k_N_per_m = T(3e5);       // stiffness [N/m]
  T d_m_per_V = T(9.013e-7);  // piezoelectric coefficient [m/V]
  T alpha = T(0.38);          // hysteresis gain [-]
  T beta_per_V = T(0.0335);   // hysteresis shape [1/V]
  T gamma_per_V = T(0.0295);  // hysteresis shape [1/V]
  double n = 1.0;             // hysteresis exponent [-], n >= 1; 1 has an exact update
  // The Prandtl-Ishlinskii stage instead of Bouc-Wen when set (stage_hysteresis.hpp):
  // m x'' + b x' + k x = k P[u], written as above with h = d u - P[u]; d is then the nominal
  // gain that scales e = u_ref - x / d, and alpha, beta, gamma, n are unused.
  std::shared_ptr<const PlayOperator> play;

  template <typename U>
  StageParameters<U> Cast() const {
    StageParameters<U> out;
    out.m_kg = U(m_kg);
    out.b_Ns_per_m = U(b_Ns_per_m);
    out.k_N_per_m = U(k_N_per_m);
    out.d_m_per_V = U(d_m_per_V);
    out.alpha = U(alpha);
    out.beta_per_V = U(beta_per_V);
    out.gamma_per_V = U(gamma_per_V);
    out.n = n;
    out.play = play;
    return out;
  }
};

using StageParams = StageParameters<double>;

// The equation of motion m x'' + b x' + k x = k (d u - h), solved for x'': its one definition,
// which the loop's plant and observer, the open-loop and sampled-data systems and the state
// matrix (StageStateMatrix, observer.hpp) all use. Mixed scalars are allowed (a logged double
// voltage with a Jet hysteresis term).
template <typename T>
struct StageMotion {
  T k_over_m, b_over_m, d_m_per_V;

  explicit StageMotion(const StageParameters<T>& p)
      : k_over_m(p.k_N_per_m / p.m_kg), b_over_m(p.b_Ns_per_m / p.m_kg), d_m_per_V(p.d_m_per_V) {}

  template <typename X, typename V, typename U, typename H>
  auto Acceleration(const X& x_m, const V& v_m_per_s, const U& u_V, const H& h_m) const {
    return k_over_m * (d_m_per_V * u_V - h_m - x_m) - b_over_m * v_m_per_s;
  }
};

// Throws InvalidArgument naming the first value that is not physical: m, b... must be finite,
// m, k, d, alpha > 0, b >= 0, n >= 1, and beta + gamma > 0 so that h saturates.
void Validate(const StageParams& params);

// Saturation value of h under a long monotone increase of u: alpha d / (beta + gamma) [m].
double HysteresisSaturation_m(const StageParams& params);

// Names in the order used by JSON files and parameter vectors.
const std::vector<std::string>& StageParameterNames();
double GetStageParameter(const StageParams& params, const std::string& name);
void SetStageParameter(StageParams& params, const std::string& name, double value);

}  // namespace pzt
