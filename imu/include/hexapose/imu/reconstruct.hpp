#pragma once
/// Velocity waveform reconstruction (paper section 3, step 4, after Trujillo & Carter 1982)
/// and the whole 1-D error-reduction chain of the paper: low-pass FIR, bias-model removal,
/// cumulative integration, reconstruction (or the smoother of smoother.hpp instead).
///
/// Over a move window [t_b, t_e] with tau = t - t_b and T = t_e - t_b, the first-order
/// correction uses v(0) = 0, x(0) = 0 and v(T) = 0:
///   (8)  v_c(tau) = v(tau) + tau (v(0) - v(T)) / T - v(0)
///   (9)  x_c(tau) = x(tau) + tau^2 (v(0) - v(T)) / (2T) - v(0) tau - x(0)
/// where v, x are the cumulative integrals over the whole record. The second-order
/// correction (the paper's eqs. (4)-(5), which it could not use) also needs the end
/// displacement D = x_true(T) - x_true(0), e.g. from the encoder: it removes
/// p(tau) = p0 + p1 tau + p2 tau^2 from v with v_c(0) = v_c(T) = 0 and x_c(T) = D:
///   p0 = v(0),  p1 T + p2 T^2 = v(T) - v(0),  p1 T^2/2 + p2 T^3/3 = x(T) - x(0) - v(0) T - D.
/// Outside the window the axis is at rest: v_c = 0, x_c = 0 before and x_c = x_c(T) after.
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "hexapose/core/enum_table.hpp"
#include "hexapose/imu/bias_model.hpp"
#include "hexapose/imu/fir.hpp"
#include "hexapose/imu/integrate.hpp"
#include "hexapose/imu/rest_detect.hpp"
#include "hexapose/imu/smoother.hpp"

namespace hexapose::imu {

/// Sample range [begin, end] (inclusive) of the window [t0, t1] [s]: the first sample with
/// t >= t0 and the last with t <= t1. OutsideRecord if t0 < t.front() or t1 > t.back()
/// (beyond half a step), TooShort if the window holds fewer than 3 samples.
SeriesCheck windowIndices(std::span<const double> t, double t0, double t1, std::size_t* begin,
                          std::size_t* end) noexcept;

struct ReconstructionSummary {
  SeriesStatus status = SeriesStatus::InvalidOptions;
  std::size_t index = 0;
  double v_start = 0.0, v_end = 0.0;    ///< v(0), v(T) of the uncorrected velocity [m/s]
  double x_start = 0.0;                 ///< x(0) [m]
  double p0 = 0.0, p1 = 0.0, p2 = 0.0;  ///< removed velocity polynomial [m/s, m/s^2, m/s^3]
  bool ok() const { return status == SeriesStatus::Ok; }
};

/// Eqs. (8)-(9) on the window [begin, end] of (t, v, x); writes v_c, x_c (size n, may alias
/// v, x). Statuses: SizeMismatch, TooShort (window < 3 samples or end >= n), NonFinite,
/// NonMonotonicTime.
ReconstructionSummary reconstructLinear(std::span<const double> t, std::span<const double> v, std::span<const double> x,
                                        std::size_t begin, std::size_t end, std::span<double> v_out,
                                        std::span<double> x_out) noexcept;

/// The second-order correction with the known end displacement D [m] (see above).
ReconstructionSummary reconstructQuadratic(std::span<const double> t, std::span<const double> v,
                                           std::span<const double> x, std::size_t begin, std::size_t end,
                                           double end_displacement, std::span<double> v_out,
                                           std::span<double> x_out) noexcept;

/// Linear interpolation of (t_src, y_src) at the times `t`; NaN outside [t_src.front(),
/// t_src.back()]. For putting an encoder record on the accelerometer's clock.
SeriesCheck resampleLinear(std::span<const double> t_src, std::span<const double> y_src, std::span<const double> t,
                           std::span<double> out) noexcept;

enum class ReconstructionMethod {
  None,       ///< plain cumulative integrals
  Linear,     ///< eqs. (8)-(9)
  Quadratic,  ///< eqs. (4)-(5) with the end displacement from the encoder
  Smoother,   ///< Kalman + RTS (smoother.hpp); fuses the encoder when one is given
};
inline constexpr EnumName<ReconstructionMethod> kReconstructionMethodNames[] = {
    {ReconstructionMethod::None, "none"},
    {ReconstructionMethod::Linear, "linear", nullptr, "eqs. 8-9"},
    {ReconstructionMethod::Quadratic, "quadratic", nullptr, "eqs. 4-5, end displacement from --encoder"},
    {ReconstructionMethod::Smoother, "smoother"},
};
HEXAPOSE_ENUM_TABLE(ReconstructionMethod, kReconstructionMethodNames, Smoother);
using ::hexapose::toString;

/// The chain of the paper; defaults are its full chain (filter, bias removal when a model
/// is given, trapezoid integration, linear reconstruction over the whole record).
struct ReduceOptions {
  bool filter = true;
  FirDesignOptions fir;  ///< sample_rate_hz is replaced by the record's mean rate
  bool remove_bias_model = false;
  BiasModel bias_model;  ///< in m/s^2, evaluated at the record's t
  IntegrationRule rule = IntegrationRule::Trapezoid;
  ReconstructionMethod method = ReconstructionMethod::Linear;
  /// Move window for Linear/Quadratic and the rest periods of the smoother:
  ///   given (window_given): [window_t0, window_t1];
  ///   otherwise Linear/Quadratic use the whole record (the paper's case: the record is the
  ///   move, starting and ending at rest; rest at both ends is checked with `rest`, and a
  ///   record that does not start and end at rest is NoRestBefore/NoRestAfter),
  ///   or, with detect_window, the window found by detectMoveWindow. The smoother always
  ///   takes the samples outside the (given or detected) window as rest.
  bool window_given = false;
  double window_t0 = 0.0, window_t1 = 0.0;
  bool detect_window = false;
  RestDetectOptions rest;
  SmootherOptions smoother;
  /// Group delay of the sensor's own response to undo before the smoother [s] (0 = off):
  /// a(t) <- a(t + delay) by linear interpolation, the last sample held. For the 2nd-order
  /// Butterworth band limit of sensor_model.hpp use bandLimitGroupDelay (the exact lag as
  /// sampled; sensor_tuning.hpp tuneReduceFromSensor sets it).
  /// Used by the Smoother method only (the paper's chain did not compensate the response).
  double sensor_delay_s = 0.0;
  /// D [m] for Quadratic; when not finite, D = encoder(t_e) - encoder(t_b).
  double end_displacement = std::numeric_limits<double>::quiet_NaN();
  bool isValid(std::string* why) const;
};

struct ReduceInput {
  std::span<const double> t;        ///< [s], strictly increasing, near-uniform for the FIR
  std::span<const double> a;        ///< measured acceleration [m/s^2]
  std::span<const double> encoder;  ///< on t's clock (resampleLinear), x's origin; NaN = none; may be empty
};

struct ReduceResult {
  SeriesStatus status = SeriesStatus::InvalidOptions;
  std::size_t index = 0;                         ///< offending sample
  std::string message;                           ///< one line: which stage failed and why (empty when ok)
  std::vector<double> a, v, x;                   ///< the chain's acceleration (filtered, bias removed), v, x
  std::size_t window_begin = 0, window_end = 0;  ///< window used (inclusive)
  std::size_t fir_taps = 0;
  double end_displacement = std::numeric_limits<double>::quiet_NaN();  ///< D used by Quadratic
  ReconstructionSummary reconstruction;
  SmootherSummary smoother;
  bool ok() const { return status == SeriesStatus::Ok; }
};

/// Runs the chain on one record. Never throws; every failure names its stage in `message`.
ReduceResult reduceMotion(const ReduceInput& input, const ReduceOptions& options);

}  // namespace hexapose::imu
