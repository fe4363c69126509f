#pragma once
/// Stationarity test of a six-axis IMU over a short fixed window (issue 8, static dwell): the
/// variance form of the SHOE / GLRT detectors of zero-velocity navigation (Skog et al., "Zero-
/// velocity detection, an algorithm evaluation", IEEE TBME 2010). Each sample enters
/// normalised by its own white-noise sigma, x_k = (f_k / sigma_f, w_k / sigma_w); at rest
/// the deviations from the window mean are noise alone, so over n samples
///   T = sum_k |x_k - mean(x)|^2  ~  chi-square with 6 (n - 1) degrees of freedom,
/// and the window is still while T stays below that distribution's upper quantile at a
/// standard normal deviate z (Wilson-Hilferty). Motion adds the signal's variance to T: a
/// 40 Hz ringing of specific-force amplitude A on one axis adds n A^2 / (2 sigma_f^2).
/// Hysteresis: still is entered on a full window below the quantile at z_enter and left
/// only above the one at z_exit >= z_enter, so that the test's own false alarms (1.3e-3 of
/// the windows at z = 3) do not end a dwell. The test looks at variance only: a constant rate
/// or acceleration (a bias) passes, so the caller adds a condition that excludes motion (the
/// commanded pose held for a settle time). Fixed-size ring buffer: push() allocates nothing,
/// throws nothing.
#include <array>

#include "hexapose/kinematics/types.hpp"

namespace hexapose::fusion {

class StationaryDetector {
 public:
  static constexpr int kMaxWindow = 512;  ///< capacity of the ring buffer [samples]

  /// `window` in [2, kMaxWindow] samples; z_enter <= z_exit, both finite.
  StationaryDetector(int window = 100, double z_enter = 3.0, double z_exit = 5.0);

  /// Empties the window; `still` is the state until the window has samples enough to say
  /// (true: known to be at rest, e.g. at a reset; the first samples then test it at z_exit,
  /// on the partial window from its second sample on).
  void reset(bool still = false) noexcept;
  /// Adds the sample normalised by the per-sample white-noise sigmas, f / sigma_f and
  /// w / sigma_w [-]; returns whether the platform is still. A non-finite sample empties the
  /// window and returns false.
  bool push(const Vec3& f_over_sigma, const Vec3& w_over_sigma) noexcept;

  int window() const noexcept { return window_; }
  int count() const noexcept { return count_; }
  bool still() const noexcept { return still_; }
  /// T of the last tested window (NaN before one) and the full window's thresholds.
  double statistic() const noexcept { return statistic_; }
  double enterThreshold() const noexcept { return enter_; }
  double exitThreshold() const noexcept { return exit_; }

 private:
  std::array<Vec6, kMaxWindow> ring_;
  int window_ = 100;
  int next_ = 0, count_ = 0;
  double z_exit_ = 5.0;
  double enter_ = 0.0, exit_ = 0.0;
  double statistic_ = 0.0;
  bool still_ = false;
};

/// The upper quantile of chi-square with `dof` degrees of freedom at the standard normal
/// deviate z (Wilson-Hilferty: dof (1 - 2/(9 dof) + z sqrt(2/(9 dof)))^3; within 0.1 % of
/// the exact quantile for dof > 100 and z <= 4).
double chiSquareQuantile(double dof, double z) noexcept;

}  // namespace hexapose::fusion
