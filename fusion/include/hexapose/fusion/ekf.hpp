#pragma once
/// Error-state extended Kalman filter of the IMU pose, driven by the six-axis IMU
/// (imu/strapdown.hpp) and corrected by pose measurements (the forward kinematics of the
/// strut encoders). Nominal state: R_b_i, v_b_i, p_b_i, accelerometer bias b_a, gyro bias b_g.
/// Error state (15): dx = (dtheta, dv, dp, db_a, db_g) with
///   R_b_i = R_nominal * Exp(dtheta)   (right perturbation, in i; conventions.md),
///   v, p, b_a, b_g additive (v, p in b).
/// With f = f_m - b_a, w = w_m - b_g, the error dynamics are
///   dtheta' = -[w]x dtheta - db_g,   dv' = -R [f]x dtheta - R db_a,   dp' = dv,
///   db_a' = n_ba,  db_g' = n_bg     (bias random walks),
/// discretised per sample as Phi = I + F dt, Q = diag(sg^2, sa^2, 0, sba^2, sbg^2) dt.
/// A pose measurement T_b_i_meas gives the residual r = (Log(R^T R_meas), p_meas - p), so
/// H selects dtheta and dp; the update uses the Joseph form and a chi-square gate.
/// Every call is allocation-free and noexcept (fixed-size Eigen only).
#include <string>

#include "hexapose/core/enum_table.hpp"
#include "hexapose/imu/strapdown.hpp"
#include "hexapose/kinematics/pose.hpp"

namespace hexapose::fusion {

using Mat15 = Eigen::Matrix<double, 15, 15>;
using Vec15 = Eigen::Matrix<double, 15, 1>;

struct EkfOptions {
  double accel_noise_density = 1e-3;       ///< white noise of f [m/s^2/sqrt(Hz)]
  double gyro_noise_density = 1e-4;        ///< white noise of w [rad/s/sqrt(Hz)]
  double accel_bias_random_walk = 1e-4;    ///< [m/s^3/sqrt(Hz)]
  double gyro_bias_random_walk = 1e-6;     ///< [rad/s^2/sqrt(Hz)]
  double initial_rotation_sigma = 1e-3;    ///< [rad]
  double initial_velocity_sigma = 1e-4;    ///< [m/s] (start at rest)
  double initial_position_sigma = 1e-4;    ///< [m]
  double initial_accel_bias_sigma = 0.05;  ///< [m/s^2]
  double initial_gyro_bias_sigma = 1e-3;   ///< [rad/s]
  /// Pose measurements whose squared Mahalanobis distance exceeds this are rejected
  /// (chi-square, 6 dof: 50 is exceeded by chance with probability 5e-9, so a 1 kHz filter
  /// rejects a good measurement about once a day, a wrong assembly mode always).
  double gate_chi2 = 50.0;
  bool isValid(std::string* why) const;
};

enum class EkfStatus {
  Ok,
  Rejected,     ///< measurement failed the chi-square gate; state unchanged
  NonFinite,    ///< NaN or Inf in the input; state unchanged
  BadTimeStep,  ///< sample not after the previous one; state unchanged
  /// The innovation covariance H P H^T + R failed its Cholesky factorisation (not positive
  /// definite: a covariance lost its definiteness); state unchanged. Never folded into NonFinite.
  NotPositiveDefinite,
};

inline constexpr EnumName<EkfStatus> kEkfStatusNames[] = {
    {EkfStatus::Ok, "ok"},
    {EkfStatus::Rejected, "rejected"},
    {EkfStatus::NonFinite, "non_finite"},
    {EkfStatus::BadTimeStep, "bad_time_step"},
    {EkfStatus::NotPositiveDefinite, "not_positive_definite"},
};
HEXAPOSE_ENUM_TABLE(EkfStatus, kEkfStatusNames, NotPositiveDefinite);
using ::hexapose::toString;

class PoseEkf {
 public:
  /// Options must pass isValid (HEXAPOSE_ENSURE: a programmer error otherwise).
  explicit PoseEkf(const EkfOptions& options = {});

  /// Starts at `state` (its time must be sample.t) with the first IMU sample and a bias guess;
  /// the covariance is set from the options' initial sigmas.
  void reset(const imu::NavState& state, const imu::ImuSample& sample, const imu::ImuBias& bias = {});

  /// Integrates to the new sample (strapdown) and propagates the covariance. g_b [m/s^2].
  EkfStatus propagate(const imu::ImuSample& sample, const Vec3& g_b) noexcept;

  /// Fuses a measured pose of the IMU frame T_b_i with covariance `R_meas` of the residual
  /// (dtheta in i [rad], dp in b [m]), 6x6.
  EkfStatus updatePose(const Pose& T_b_i_measured, const Mat66& R_meas) noexcept;

  const imu::NavState& state() const noexcept { return state_; }
  const imu::ImuBias& bias() const noexcept { return bias_; }
  const Mat15& covariance() const noexcept { return P_; }
  /// Squared Mahalanobis distance of the last pose residual (gated or not).
  double lastMahalanobis2() const { return last_d2_; }

 private:
  EkfOptions options_;
  imu::NavState state_;
  imu::ImuBias bias_;
  imu::ImuSample last_sample_;
  Mat15 P_ = Mat15::Identity();
  double last_d2_ = 0.0;
};

}  // namespace hexapose::fusion
