#pragma once
/// Zero-input bias drift model, paper eq. (2): y(t) = C0 + C1 exp(-t/T), fitted to a
/// zero-input record by Levenberg-Marquardt (Ceres, in the separate target hexapose::imu_fit), and the
/// residual checks of eq. (3): e(t) = a_out(t) - y(t) should be stationary with negligible
/// autocorrelation beyond lag 1.
///
/// Units: `t` [s] on the clock of the zero-input record (the model keeps its origin); y in
/// the unit of the record (V for a raw `t, volts` file, m/s^2 for `t, a`). C0, C1 carry that
/// unit, T is in s.
#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <string>

#include "hexapose/core/enum_table.hpp"

namespace hexapose::imu {

/// The fitted model; evaluate() gives the bias at time t [s] since the record start.
struct BiasModel {
  double c0 = 0.0;             ///< asymptotic level (unit of the record)
  double c1 = 0.0;             ///< initial excess over c0 (unit of the record)
  double time_constant = 1.0;  ///< T [s], > 0
  double t0 = 0.0;             ///< time origin [s]: the first sample of the zero-input record
  /// y(t) = c0 + c1 exp(-(t - t0)/T), t [s] on the record's clock.
  double evaluate(double t) const;
};

/// Residual statistics of eq. (3).
struct ResidualStats {
  std::size_t count = 0;
  double mean = 0.0;
  double rms = 0.0;            ///< sqrt(mean(e^2))
  double std_dev = 0.0;        ///< sample standard deviation
  double autocorr_lag1 = 0.0;  ///< normalised autocorrelation rho(1) of e - mean(e)
  double autocorr_lag2 = 0.0;  ///< rho(2)
};

/// Mean, RMS and lag-1/lag-2 autocorrelation of `e` (needs >= 3 finite samples; returns
/// count = 0 otherwise).
ResidualStats residualStatistics(std::span<const double> e) noexcept;

enum class BiasFitStatus {
  Converged,
  NoConvergence,     ///< Ceres stopped without meeting its tolerances
  TooShort,          ///< fewer than 8 samples
  NonFinite,         ///< NaN or Inf in t or y
  NonMonotonicTime,  ///< t not strictly increasing
  InvalidOptions,
  /// Converged, but the covariance is rank deficient: the record does not determine the
  /// three parameters separately (e.g. T >> record length makes the curve a straight line,
  /// or no drift at all). The fit is usable; the uncertainties are not.
  Degenerate,
};

inline constexpr EnumName<BiasFitStatus> kBiasFitStatusNames[] = {
    {BiasFitStatus::Converged, "converged"},
    {BiasFitStatus::NoConvergence, "no_convergence"},
    {BiasFitStatus::TooShort, "too_short"},
    {BiasFitStatus::NonFinite, "non_finite"},
    {BiasFitStatus::NonMonotonicTime, "non_monotonic_time"},
    {BiasFitStatus::InvalidOptions, "invalid_options"},
    {BiasFitStatus::Degenerate, "degenerate"},
};
HEXAPOSE_ENUM_TABLE(BiasFitStatus, kBiasFitStatusNames, Degenerate);
using ::hexapose::toString;

struct BiasFitOptions {
  int max_iterations = 200;
  double function_tolerance = 1e-12;
  double parameter_tolerance = 1e-12;
  /// Starting values: T is scanned on a log grid from `min_time_constant_factor` to
  /// `max_time_constant_factor` times the record length; for each T the best C0, C1 follow
  /// by linear least squares, and the best triple starts Levenberg-Marquardt.
  double min_time_constant_factor = 0.01;
  double max_time_constant_factor = 1000.0;
  int start_grid = 120;
  bool isValid(std::string* why) const;
};

struct BiasFitSummary {
  BiasFitStatus status = BiasFitStatus::NonFinite;
  BiasModel model;          ///< the fit
  BiasModel initial_model;  ///< the automatic starting values
  /// Covariance of (C0, C1, T), scaled by the residual variance s^2 = sum(e^2)/(n - 3).
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double sigma_c0 = 0.0, sigma_c1 = 0.0, sigma_time_constant = 0.0;  ///< 1-sigma
  ResidualStats residuals;
  /// sqrt((1 + rho1) / (1 - rho1)) for the residual's lag-1 autocorrelation rho1 > 0 (1
  /// otherwise): the factor by which the white-residual sigmas above understate the
  /// uncertainty when e(t) is AR(1)-correlated rather than white as eq. (3) assumes.
  double correlation_inflation = 1.0;
  int iterations = 0;
  double final_cost = 0.0;    ///< 0.5 sum(e^2)
  std::size_t bad_index = 0;  ///< offending sample for NonFinite / NonMonotonicTime
  std::string message;        ///< Ceres' report line or the reason for failure
  bool usable() const { return status == BiasFitStatus::Converged || status == BiasFitStatus::Degenerate; }
};

/// Fits eq. (2) to the zero-input record (t [s], y); the model's origin t0 is t[0]. Never throws.
/// Defined in hexapose::imu_fit (CMake component imu_fit, needs Ceres): link that to call it.
BiasFitSummary fitBiasModel(std::span<const double> t, std::span<const double> y, const BiasFitOptions& options = {});

}  // namespace hexapose::imu
