#pragma once
/// Fixed-interval smoother (Kalman filter forward, Rauch-Tung-Striebel backward) for a
/// single-axis accelerometer on a linear axis. Beyond the paper: it replaces the velocity
/// reconstruction of eqs. (8)-(9) by the optimal estimate under an explicit error model,
/// using every rest sample as a zero-velocity measurement, and optionally fuses an encoder.
///
/// Model (state s = [x, v, b] or [x, v, b, k]; x [m], v [m/s], b [m/s^2], k [1]):
///   accelerometer  a_m = (1 + k) a + b + w,   w white, PSD q_a = accel_noise_density^2
///   so             a  ~= a_m - b - k a_m   (first order in k, linear in the state)
///   dynamics       x' = v,  v' = a_m - b - k a_m - w,  b' = w_b (PSD bias_random_walk^2),
///                  k' = w_k (PSD scale_random_walk^2)
/// discretised per step h with the mean input u = (a_m[i] + a_m[i+1]) / 2 (the trapezoid rule),
/// so with no measurements and b = k = 0 the mean is exactly the cumulative trapezoid
/// integral. Q is the exact discretisation of the white inputs for that F.
/// Measurements: v = 0 (variance zupt_sigma^2) at rest samples; x = encoder (variance
/// encoder_sigma^2) where an encoder sample is given, or x + a/(2 pi f)^2 with
/// a = a_m - b - k a_m when encoder_compliance_hz = f > 0.
#include <cstddef>
#include <span>
#include <string>

#include "hexapose/imu/integrate.hpp"

namespace hexapose::imu {

struct SmootherOptions {
  double accel_noise_density = 1e-3;     ///< sqrt(q_a) [m/s^2/sqrt(Hz)]
  double bias_random_walk = 1e-4;        ///< sqrt(q_b) [m/s^3/sqrt(Hz)]
  double initial_bias = 0.0;             ///< prior mean of b [m/s^2] (after any bias-model removal)
  double initial_bias_sigma = 0.1;       ///< prior 1-sigma of b [m/s^2]
  double initial_position_sigma = 1e-9;  ///< prior 1-sigma of x at t[0] (x(t0) = 0) [m]
  double initial_velocity_sigma = 1e-6;  ///< prior 1-sigma of v at t[0] [m/s]
  bool estimate_scale_factor = false;    ///< add k to the state (observable only with an encoder)
  double initial_scale_sigma = 0.01;     ///< prior 1-sigma of k [1]
  double scale_random_walk = 0.0;        ///< sqrt(q_k) [1/sqrt(s)]
  double zupt_sigma = 1e-4;              ///< zero-velocity measurement 1-sigma [m/s]
  double encoder_sigma = 35e-6;          ///< encoder measurement 1-sigma [m]
  /// When > 0: the encoder reads the drive side of a compliant strut whose axial mode is at
  /// this frequency f [Hz], so it sees x + a / (2 pi f)^2 (the quasi-static deflection of the
  /// spring that carries the carriage's inertia force); the measurement model includes it.
  double encoder_compliance_hz = 0.0;
  bool isValid(std::string* why) const;
};

/// Inputs, all of the same length n as `t` except where said.
struct SmootherInput {
  std::span<const double> t;            ///< [s], strictly increasing
  std::span<const double> a;            ///< measured acceleration a_m [m/s^2]
  std::span<const unsigned char> rest;  ///< 1 where the axis is at rest (zero velocity); may be empty
  std::span<const double> encoder;      ///< encoder displacement [m] on x's origin, NaN = no sample; may be empty
};

struct SmootherSummary {
  SeriesStatus status = SeriesStatus::InvalidOptions;
  std::size_t index = 0;                          ///< offending sample
  std::size_t zupt_count = 0, encoder_count = 0;  ///< measurements used
  double bias_start = 0.0, bias_end = 0.0;        ///< smoothed b at the first and last sample [m/s^2]
  double scale_factor = 0.0;                      ///< smoothed k (0 when not estimated)
  double final_position_sigma = 0.0;              ///< smoothed 1-sigma of x at the last sample [m]
  bool ok() const { return status == SeriesStatus::Ok; }
};

/// Output spans (size n): smoothed x [m], v [m/s], and the acceleration a_m - b - k a_m
/// [m/s^2]; `sigma_x` (may be empty) gets the smoothed 1-sigma of x.
struct SmootherOutput {
  std::span<double> x, v, a, sigma_x;
};

/// Runs the forward filter and the RTS pass. Statuses: InvalidOptions, SizeMismatch,
/// TooShort (< 2 samples), NonFinite, NonMonotonicTime, Diverged. A record with neither rest
/// samples nor encoder samples is not an error (it is dead reckoning from the prior) but the
/// caller sees zupt_count = encoder_count = 0. Allocates its O(n) storage; never throws.
SmootherSummary smoothMotion(const SmootherInput& input, const SmootherOptions& options, const SmootherOutput& output);

}  // namespace hexapose::imu
