#include "hexapose/fusion/pose_corrector.hpp"

#include <Eigen/LU>
#include <cmath>

#include "hexapose/fusion/seeded_fk.hpp"
#include "hexapose/imu/gravity.hpp"
#include "hexapose/kinematics/inverse.hpp"

namespace hexapose::fusion {

bool CorrectorOptions::isValid(std::string* why) const {
  if (!ekf.isValid(why) || !fk.isValid(why)) return false;
  if (!(compliance.platform_mass >= 0.0) || !(compliance.strut_stiffness >= 0.0)) {
    if (why != nullptr) *why = "compliance platform_mass and strut_stiffness must be >= 0";
    return false;
  }
  if (!(imu_delay >= 0.0 && imu_delay < 0.1)) {
    if (why != nullptr) *why = "imu_delay must be in [0, 0.1) s";
    return false;
  }
  if (!(strut_length_sigma > 0.0) || !(max_strut_correction > 0.0)) {
    if (why != nullptr) *why = "strut_length_sigma and max_strut_correction must be > 0";
    return false;
  }
  return true;
}

const char* toString(CorrectorStatus status) {
  switch (status) {
    case CorrectorStatus::Ok:
      return "ok";
    case CorrectorStatus::ImuOnly:
      return "imu_only";
    case CorrectorStatus::MeasurementRejected:
      return "measurement_rejected";
    case CorrectorStatus::CorrectionClamped:
      return "correction_clamped";
    case CorrectorStatus::NonFinite:
      return "non_finite";
    case CorrectorStatus::NotInitialised:
      return "not_initialised";
  }
  return "unknown";
}

PoseCorrector::PoseCorrector(const Geometry& geometry, const CorrectorOptions& options)
    : geometry_(geometry),
      options_(options),
      T_i_p_(geometry.T_p_i.inverse()),
      g_b_(imu::gravityInBase(geometry.site.latitude_rad, geometry.site.height_m, geometry.R_level_b,
                              geometry.site.gravity)),
      ekf_(options.ekf) {}

imu::ImuSample PoseCorrector::leadCompensated(const imu::ImuSample& sample) const {
  if (options_.imu_delay <= 0.0) return sample;
  const double dt = sample.t - last_raw_.t;
  if (!(dt > 0.0)) return sample;  // the EKF reports the bad time step
  const double k = options_.imu_delay / dt;
  imu::ImuSample s = sample;
  s.f_i += k * (sample.f_i - last_raw_.f_i);
  s.w_i += k * (sample.w_i - last_raw_.w_i);
  return s;
}

Pose PoseCorrector::platformFromImu(const imu::NavState& x) const { return Pose{x.R_b_i, x.p_b_i} * T_i_p_; }

CorrectorStatus PoseCorrector::reset(const imu::ImuSample& sample, const StrutLengths& lengths, const Pose& T_b_p_seed,
                                     const imu::ImuBias& bias) {
  Pose T_b_p;
  const FkSummary fk = forwardKinematics(geometry_, lengths, T_b_p_seed, &T_b_p, options_.fk);
  if (fk.status == FkStatus::NonFinite || !sample.f_i.allFinite() || !sample.w_i.allFinite()) {
    return CorrectorStatus::NonFinite;
  }
  if (!fk.converged()) return CorrectorStatus::ImuOnly;
  const Pose T_b_i = T_b_p * geometry_.T_p_i;
  imu::NavState x;
  x.t = sample.t;
  x.R_b_i = T_b_i.R;
  x.p_b_i = T_b_i.p;
  ekf_.reset(x, sample, bias);
  last_raw_ = sample;
  last_T_b_p_ = T_b_p;
  initialised_ = true;
  return CorrectorStatus::Ok;
}

CorrectorStatus PoseCorrector::step(const imu::ImuSample& raw_sample, const StrutLengths& measured_lengths,
                                    const Pose& T_b_p_commanded, CorrectorOutput* out) noexcept {
  if (!initialised_) return CorrectorStatus::NotInitialised;
  if (!T_b_p_commanded.allFinite()) return CorrectorStatus::NonFinite;
  out->t = raw_sample.t;
  const imu::ImuSample sample = leadCompensated(raw_sample);
  if (ekf_.propagate(sample, g_b_) != EkfStatus::Ok) return CorrectorStatus::NonFinite;
  last_raw_ = raw_sample;
  out->T_b_p_predicted = platformFromImu(ekf_.state());

  StrutLengths lengths = measured_lengths;
  out->strut_flex.setZero();
  if (options_.compliance.enabled()) {
    const Pose& T = out->T_b_p_predicted;
    const Vec3 a_b = ekf_.state().R_b_i * (sample.f_i - ekf_.bias().b_a) + g_b_;
    Mat66 J;
    inverseKinematics(geometry_, T, nullptr, &J);
    Vec6 wrench;
    wrench << options_.compliance.platform_mass * (T.R.transpose() * a_b), Vec3::Zero();
    out->strut_flex = J.transpose().partialPivLu().solve(wrench) / options_.compliance.strut_stiffness;
    lengths -= out->strut_flex;
  }
  const SeededFkResult fk =
      seededForwardKinematics(geometry_, lengths, out->T_b_p_predicted, last_T_b_p_, &out->T_b_p_fk, options_.fk);
  out->fk = fk.summary;
  out->fk_used_fallback = fk.used_fallback;
  CorrectorStatus status = CorrectorStatus::Ok;
  if (fk.summary.converged()) {
    // Pose covariance of the FK solution: sigma_l^2 (J^T J)^-1 with J = d lengths / d xi_p,
    // then mapped to the EKF residual (dtheta_i, dp_b): dtheta_i = R_p_i^T phi,
    // dp_b = R_b_p (rho - [p_p_i]x phi).
    Mat66 J;
    inverseKinematics(geometry_, out->T_b_p_fk, nullptr, &J);
    const Mat66 J_inv = J.partialPivLu().inverse();
    const double var = options_.strut_length_sigma * options_.strut_length_sigma;
    const Mat66 cov_xi = var * J_inv * J_inv.transpose();
    Mat66 A = Mat66::Zero();
    A.block<3, 3>(0, 3) = geometry_.T_p_i.R.transpose();
    A.block<3, 3>(3, 0) = out->T_b_p_fk.R;
    A.block<3, 3>(3, 3) = -out->T_b_p_fk.R * hat(geometry_.T_p_i.p);
    const Mat66 R_meas = A * cov_xi * A.transpose();
    out->ekf_update = ekf_.updatePose(out->T_b_p_fk * geometry_.T_p_i, R_meas);
    if (out->ekf_update == EkfStatus::NonFinite) return CorrectorStatus::NonFinite;
    if (out->ekf_update == EkfStatus::Rejected) status = CorrectorStatus::MeasurementRejected;
  } else {
    if (fk.summary.status == FkStatus::NonFinite) return CorrectorStatus::NonFinite;
    status = CorrectorStatus::ImuOnly;
  }

  out->T_b_p_fused = platformFromImu(ekf_.state());
  out->p_b_tcp = out->T_b_p_fused.act(geometry_.p_p_tcp);
  out->xi_error = poseError(T_b_p_commanded, out->T_b_p_fused);
  const StrutLengths l_commanded = inverseKinematics(geometry_, T_b_p_commanded);
  out->strut_corrections = inverseKinematics(geometry_, retract(T_b_p_commanded, -out->xi_error)) - l_commanded;
  if (!out->strut_corrections.allFinite() || !out->T_b_p_fused.allFinite()) return CorrectorStatus::NonFinite;
  if (out->strut_corrections.cwiseAbs().maxCoeff() > options_.max_strut_correction) {
    out->strut_corrections.setZero();
    if (status == CorrectorStatus::Ok) status = CorrectorStatus::CorrectionClamped;
  }
  last_T_b_p_ = out->T_b_p_fused;
  return status;
}

}  // namespace hexapose::fusion
