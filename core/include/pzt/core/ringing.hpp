#pragma once
// Ringing of the applied voltage of a sampled loop: a discrete controller whose derivative is
// fast against Ts can settle the position while the voltage keeps alternating between its
// limits. Measured on the held voltage after the position has arrived.

#include <vector>

namespace pzt {

struct Ringing {
  double from_s = 0.0;             // start of the measured window (arrival)
  double total_variation_V = 0.0;  // sum |u_k - u_k-1| over the window
  double du_rms_V_per_s = 0.0;     // RMS of (u_k - u_k-1) / Ts over the window
  double peak_to_peak_V = 0.0;     // max u - min u over the window
  double frequency_Hz = 0.0;       // half the sign changes of du per second
};

// MeasureRinging's window fed one sample at a time, for loops that keep no trace: the same
// sums in the same order, so Result equals MeasureRinging over the samples added.
class RingingWindow {
 public:
  void Add(double t_s, double u_V);
  void Clear() { *this = RingingWindow(); }
  Ringing Result(double from_s) const;

 private:
  long samples_ = 0, sign_changes_ = 0;
  double first_t_ = 0, last_t_ = 0, last_u_ = 0, last_du_ = 0;
  double lo_ = 0, hi_ = 0, sum_sq_ = 0, total_variation_ = 0;
};

// u_V[k] held over [t_s[k], t_s[k+1]); the window starts at the first sample at or after
// from_s. Empty or one-sample windows give zeros.
Ringing MeasureRinging(const std::vector<double>& t_s, const std::vector<double>& u_V,
                       double from_s);

// The arrival time of a step: the first sample from which |x - final| stays within
// band * |final| (2 % by default) to the end; the last sample's time if it never settles.
double ArrivalTime(const std::vector<double>& t_s, const std::vector<double>& x, double final_value,
                   double band = 0.02);

}  // namespace pzt
