#include "hexapose/fusion/ekf.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "hexapose/core/ensure.hpp"
#include "hexapose/core/option_checks.hpp"

namespace hexapose::fusion {
namespace {
constexpr int kTheta = 0, kVel = 3, kPos = 6, kBa = 9, kBg = 12;
}

bool EkfOptions::isValid(std::string* why) const {
  return HEXAPOSE_OPTION_NON_NEGATIVE(accel_noise_density) && HEXAPOSE_OPTION_NON_NEGATIVE(gyro_noise_density) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(accel_bias_random_walk) && HEXAPOSE_OPTION_NON_NEGATIVE(gyro_bias_random_walk) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(initial_rotation_sigma) && HEXAPOSE_OPTION_NON_NEGATIVE(initial_velocity_sigma) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(initial_position_sigma) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(initial_accel_bias_sigma) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(initial_gyro_bias_sigma) && HEXAPOSE_OPTION_POSITIVE(gate_chi2);
}

PoseEkf::PoseEkf(const EkfOptions& options) : options_(options) { HEXAPOSE_ENSURE_VALID(options); }

void PoseEkf::reset(const imu::NavState& state, const imu::ImuSample& sample, const imu::ImuBias& bias) {
  state_ = state;
  last_sample_ = sample;
  bias_ = bias;
  Vec15 sigma;
  sigma << Vec3::Constant(options_.initial_rotation_sigma), Vec3::Constant(options_.initial_velocity_sigma),
      Vec3::Constant(options_.initial_position_sigma), Vec3::Constant(options_.initial_accel_bias_sigma),
      Vec3::Constant(options_.initial_gyro_bias_sigma);
  P_ = sigma.cwiseProduct(sigma).asDiagonal();
}

EkfStatus PoseEkf::propagate(const imu::ImuSample& sample, const Vec3& g_b) noexcept {
  imu::NavState next;
  const imu::StrapdownStatus s = imu::strapdownStep(state_, last_sample_, sample, g_b, &next, bias_);
  if (s == imu::StrapdownStatus::NonFinite) return EkfStatus::NonFinite;
  if (s != imu::StrapdownStatus::Ok) return EkfStatus::BadTimeStep;
  const double dt = sample.t - last_sample_.t;
  // Linearise about the mid-interval rate and force, with the start attitude.
  const Vec3 w = 0.5 * (sample.w_i + last_sample_.w_i) - bias_.b_g;
  const Vec3 f = 0.5 * (sample.f_i + last_sample_.f_i) - bias_.b_a;
  const Mat3& R = state_.R_b_i;
  Mat15 Phi = Mat15::Identity();
  Phi.block<3, 3>(kTheta, kTheta) -= hat(w) * dt;
  Phi.block<3, 3>(kTheta, kBg) = -Mat3::Identity() * dt;
  Phi.block<3, 3>(kVel, kTheta) = -R * hat(f) * dt;
  Phi.block<3, 3>(kVel, kBa) = -R * dt;
  Phi.block<3, 3>(kPos, kVel) = Mat3::Identity() * dt;
  P_ = Phi * P_ * Phi.transpose();
  const double sg = options_.gyro_noise_density, sa = options_.accel_noise_density;
  const double sba = options_.accel_bias_random_walk, sbg = options_.gyro_bias_random_walk;
  for (int k = 0; k < 3; ++k) {
    P_(kTheta + k, kTheta + k) += sg * sg * dt;
    P_(kVel + k, kVel + k) += sa * sa * dt;
    P_(kBa + k, kBa + k) += sba * sba * dt;
    P_(kBg + k, kBg + k) += sbg * sbg * dt;
  }
  state_ = next;
  last_sample_ = sample;
  return EkfStatus::Ok;
}

EkfStatus PoseEkf::updatePose(const Pose& T_b_i_measured, const Mat66& R_meas) noexcept {
  if (!T_b_i_measured.allFinite() || !R_meas.allFinite()) return EkfStatus::NonFinite;
  Vec6 r;
  r.head<3>() = logSO3(state_.R_b_i.transpose() * T_b_i_measured.R);
  r.tail<3>() = T_b_i_measured.p - state_.p_b_i;
  // H = [I 0 0 0 0; 0 0 I 0 0]: pick the (dtheta, dp) blocks instead of multiplying.
  Eigen::Matrix<double, 15, 6> PHt;
  PHt.leftCols<3>() = P_.middleCols<3>(kTheta);
  PHt.rightCols<3>() = P_.middleCols<3>(kPos);
  Mat66 S;
  S.topRows<3>() = PHt.middleRows<3>(kTheta);
  S.bottomRows<3>() = PHt.middleRows<3>(kPos);
  S += R_meas;
  if (!S.allFinite()) return EkfStatus::NonFinite;
  const Eigen::LLT<Mat66> llt(S);
  if (llt.info() != Eigen::Success) return EkfStatus::NotPositiveDefinite;
  last_d2_ = r.dot(llt.solve(r));
  if (!std::isfinite(last_d2_)) return EkfStatus::NonFinite;
  if (last_d2_ > options_.gate_chi2) return EkfStatus::Rejected;
  const Eigen::Matrix<double, 15, 6> K = llt.solve(PHt.transpose()).transpose();
  const Vec15 dx = K * r;
  // Joseph form: P = (I - K H) P (I - K H)^T + K R K^T, symmetric and positive by construction.
  Mat15 IKH = Mat15::Identity();
  IKH.middleCols<3>(kTheta) -= K.leftCols<3>();
  IKH.middleCols<3>(kPos) -= K.rightCols<3>();
  P_ = IKH * P_ * IKH.transpose() + K * R_meas * K.transpose();
  state_.R_b_i = state_.R_b_i * expSO3(dx.segment<3>(kTheta));
  state_.v_b_i += dx.segment<3>(kVel);
  state_.p_b_i += dx.segment<3>(kPos);
  bias_.b_a += dx.segment<3>(kBa);
  bias_.b_g += dx.segment<3>(kBg);
  return EkfStatus::Ok;
}

}  // namespace hexapose::fusion
