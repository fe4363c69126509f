#include "hexapose/fusion/pose_corrector.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "hexapose/core/option_checks.hpp"
#include "hexapose/fusion/seeded_fk.hpp"
#include "hexapose/imu/gravity.hpp"
#include "hexapose/kinematics/inverse.hpp"

namespace hexapose::fusion {
namespace {

/// a clamped to length at most `bound`.
Vec3 clampNorm(const Vec3& a, double bound) noexcept {
  const double n = a.norm();
  return n > bound ? Vec3(a * (bound / n)) : a;
}

/// Status precedence: the most serious condition of a cycle is the one reported.
int severity(CorrectorStatus s) noexcept {
  switch (s) {
    case CorrectorStatus::NonFinite:
      return 100;
    case CorrectorStatus::BadTimeStep:
      return 90;
    case CorrectorStatus::ImuFault:
      return 80;
    case CorrectorStatus::TimeGap:
      return 70;
    case CorrectorStatus::ImuSaturated:
      return 60;
    case CorrectorStatus::SingularJacobian:
      return 45;
    case CorrectorStatus::ImuOnly:
      return 40;
    case CorrectorStatus::MeasurementRejected:
      return 35;
    case CorrectorStatus::CommandNonFinite:
      return 30;
    case CorrectorStatus::StrutSkipped:
      return 20;
    case CorrectorStatus::CorrectionClamped:
      return 10;
    // A consequence, not a cause: any input fault raised in the same cycle names it better.
    case CorrectorStatus::EncoderFallback:
      return 5;
    default:
      return 0;
  }
}

void raise(CorrectorStatus* status, CorrectorStatus s, unsigned* flags) noexcept {
  *flags |= 1u << static_cast<unsigned>(s);
  if (severity(s) > severity(*status)) *status = s;
}

}  // namespace

bool CorrectorOptions::isValid(std::string* why) const {
  return HEXAPOSE_OPTION_NESTED(ekf) && HEXAPOSE_OPTION_NESTED(fk) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(compliance.platform_mass) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(compliance.strut_stiffness) && HEXAPOSE_OPTION_NESTED(machine) &&
         HEXAPOSE_OPTION_POSITIVE(strut_gate_chi2) && HEXAPOSE_OPTION_NON_NEGATIVE(compliance_random_walk) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(backlash_random_walk) && HEXAPOSE_OPTION_POSITIVE(derivative_cutoff_hz) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(imu_model_correlation_time) && HEXAPOSE_OPTION_NON_NEGATIVE(accel_range) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(gyro_range) && HEXAPOSE_OPTION_AT_LEAST(nis_window, 1) &&
         HEXAPOSE_OPTION_POSITIVE(nis_threshold) && HEXAPOSE_OPTION_AT_LEAST(recover_cycles, 0) &&
         HEXAPOSE_OPTION_AT_LEAST(relock_cycles, 1) && HEXAPOSE_OPTION_AT_LEAST(max_fallback_cycles, 1) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(frozen_encoder_travel) && HEXAPOSE_OPTION_NON_NEGATIVE(fallback_max_position) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(fallback_max_rotation) && HEXAPOSE_OPTION_POSITIVE(fallback_rate) &&
         HEXAPOSE_OPTION_POSITIVE(max_time_gap) && HEXAPOSE_OPTION_IN_RANGE(imu_delay, 0.0, 0.1, "in [0, 0.1) s") &&
         ((std::isfinite(imu_band_limit_inverse[0]) && std::isfinite(imu_band_limit_inverse[1]) &&
           std::isfinite(imu_band_limit_inverse[2])) ||
          detail::optionFailed(why, "imu_band_limit_inverse", "finite", imu_band_limit_inverse[0])) &&
         HEXAPOSE_OPTION_POSITIVE(strut_length_sigma) && HEXAPOSE_OPTION_POSITIVE(max_strut_correction) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(encoder_resolution) && HEXAPOSE_OPTION_NON_NEGATIVE(process_force_sigma) &&
         (process_force_sigma == 0.0 || (machine.flex.enabled() && machine.sag.mass > 0.0) ||
          detail::optionFailed(why, "process_force_sigma", "0 without a flex model and machine.sag.mass > 0",
                               process_force_sigma)) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(stationary_settle_time) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(stationary_command_tolerance) &&
         HEXAPOSE_OPTION_IN_RANGE(stationary_window, 2, StationaryDetector::kMaxWindow + 1, "in [2, 512] samples") &&
         HEXAPOSE_OPTION_FINITE(stationary_threshold_z) &&
         HEXAPOSE_OPTION_IN_RANGE(stationary_exit_z, stationary_threshold_z, INFINITY, ">= stationary_threshold_z") &&
         HEXAPOSE_OPTION_NON_NEGATIVE(stationary_velocity_sigma) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(stationary_position_walk) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(stationary_rotation_walk);
}

bool useEncoderResolution(double resolution, CorrectorOptions* options) noexcept {
  if (!options->machine.flex.enabled() || !(resolution > 0.0) || !std::isfinite(resolution)) return false;
  options->strut_length_sigma = resolution / std::sqrt(12.0);
  options->encoder_resolution = resolution;  // the consider analysis's quantisation
  return true;
}

void deriveEncoderNoise(const Geometry& geometry, double resolution, double strut_length_sigma,
                        CorrectorOptions* options) {
  if (strut_length_sigma != 0.0) {
    options->strut_length_sigma = strut_length_sigma;  // a negative or NaN one: isValid refuses it by name
  } else {
    options->strut_length_sigma = CorrectorOptions{}.strut_length_sigma;
    useEncoderResolution(resolution, options);
  }
  adaptToHoldingGyro(geometry, options);
}

bool adaptToHoldingGyro(const Geometry& geometry, CorrectorOptions* options) {
  const double one_second = 1.0;
  const double radius = geometry.P_p.colwise().norm().mean();
  const double gyro_angle = options->ekf.gyro_noise_density * std::sqrt(one_second);
  if (!options->machine.flex.enabled() || !(radius > 0.0) || !(gyro_angle < options->strut_length_sigma / radius)) {
    return false;
  }
  options->compliance_consider = true;
  options->backlash_consider = true;
  options->imu_model_correlation_time = 0.1;
  options->publish_when_more_certain = true;
  options->recover_cycles = std::max(options->recover_cycles, 300);
  options->fallback_max_position = 0.0;
  options->fallback_max_rotation = 0.0;
  return true;
}

namespace {

/// The compliance errors are in the filter's covariance, as states or as consider parameters
/// (states win when both are set); otherwise their prior enters as noise of the dynamic flex.
bool complianceInCovariance(const CorrectorOptions& o) noexcept { return o.compliance_states || o.compliance_consider; }

/// The options, after requireValid (the constructor's first initialiser runs it).
const CorrectorOptions& validated(const CorrectorOptions& o) {
  requireValid(o, "CorrectorOptions");
  return o;
}

MachineModel effectiveModel(const CorrectorOptions& o) {
  MachineModel m = o.machine;
  if (!m.flex.enabled() && o.compliance.enabled()) {
    m.flex.mass_over_stiffness.setConstant(o.compliance.platform_mass / o.compliance.strut_stiffness);
  }
  return m;
}

Geometry withLeverArm(Geometry g, const MachineModel& m) {
  if (!m.imu.lever_arm.isZero(0.0)) g.T_p_i.p = m.imu.lever_arm;
  return g;
}

StrutEkfOptions filterOptions(const CorrectorOptions& o) {
  StrutEkfOptions f;
  f.nav = o.ekf;
  f.strut_gate_chi2 = o.strut_gate_chi2;
  f.keep_prior = o.keep_filter_prior;
  // neither states nor consider parameters: their prior enters as noise (step()), the states stay at 0
  f.compliance_random_walk = complianceInCovariance(o) ? o.compliance_random_walk : 0.0;
  f.consider_compliance = o.compliance_consider && !o.compliance_states;
  f.consider_backlash = o.backlash_consider;
  f.backlash_random_walk = o.backlash_random_walk;
  f.consider_analysis = o.consider_analysis;
  f.analysis_quantisation = o.encoder_resolution;
  return f;
}

}  // namespace

PoseCorrector::PoseCorrector(const Geometry& geometry, const CorrectorOptions& options)
    : geometry_(withLeverArm(geometry, effectiveModel(validated(options)))),
      options_(options),
      model_(effectiveModel(options)),
      T_i_p_(geometry_.T_p_i.inverse()),
      g_b_(imu::gravityInBase(geometry.site.latitude_rad, geometry.site.height_m, geometry.R_level_b,
                              geometry.site.gravity)),
      ekf_(filterOptions(options)),
      detector_(options.stationary_window, options.stationary_threshold_z, options.stationary_exit_z) {
  // measured axes -> nominal mount axes: f = R_mount (I + S)^-1 f_meas (machine_model.hpp)
  const Mat3 R_mount = expSO3(model_.imu.mount_rotation);
  A_accel_ = R_mount * (Mat3::Identity() + model_.imu.accel_scale_misalignment).inverse();
  A_gyro_ = R_mount * (Mat3::Identity() + model_.imu.gyro_scale_misalignment).inverse();
  lead_ = options_.imu_delay + model_.imu.time_offset;
  const std::array<double, 3>& c = options_.imu_band_limit_inverse;
  band_limit_inverse_ = c[0] != 0.0 || c[1] != 0.0 || c[2] != 0.0;
  // step() is noexcept, and so is every helper of this file it calls: a helper that loses its
  // noexcept stops the build here (step's callees elsewhere: tests/fusion/outcome_test.cpp)
  static_assert(noexcept(calibrated(last_raw_)));
  static_assert(noexcept(leadCompensated(last_raw_)));
  static_assert(noexcept(bandLimitInverseAccel(last_raw_, nullptr)));
  static_assert(noexcept(platformFromImu(ekf_.state())));
  static_assert(noexcept(fillHeld(nullptr)));
  static_assert(noexcept(filterMoreCertain(std::declval<const Mat66&>(), last_flex_static_, last_flex_static_)));
  static_assert(noexcept(playBacklash(0, 0.0)));
  static_assert(noexcept(raise(nullptr, CorrectorStatus::Ok, nullptr)));
  static_assert(noexcept(clampNorm(g_b_, 0.0)));
}

imu::ImuSample PoseCorrector::leadCompensated(const imu::ImuSample& sample) const noexcept {
  if (lead_ == 0.0) return sample;
  const double dt = sample.t - last_good_.t;
  if (!(dt > 0.0)) return sample;
  const double k = lead_ / dt;
  imu::ImuSample s = sample;
  s.f_i += k * (sample.f_i - last_good_.f_i);
  s.w_i += k * (sample.w_i - last_good_.w_i);
  return s;
}

bool PoseCorrector::bandLimitInverseAccel(const imu::ImuSample& sample, Vec3* f_i) const noexcept {
  // The FIR needs three samples one period apart (its design): else the caller keeps the lead.
  const double dt = sample.t - last_good_.t;
  const double dt_before = last_good_.t - last_good2_.t;
  if (!(dt > 0.0) || !(dt_before > 0.0) || !(std::abs(dt - dt_before) <= 0.01 * dt)) return false;
  const std::array<double, 3>& c = options_.imu_band_limit_inverse;
  const double k = model_.imu.time_offset / dt;
  *f_i = c[0] * sample.f_i + c[1] * last_good_.f_i + c[2] * last_good2_.f_i + k * (sample.f_i - last_good_.f_i);
  return true;
}

imu::ImuSample PoseCorrector::calibrated(const imu::ImuSample& sample) const noexcept {
  imu::ImuSample s = sample;
  s.f_i = A_accel_ * sample.f_i;
  s.w_i = A_gyro_ * sample.w_i;
  return s;
}

Pose PoseCorrector::platformFromImu(const imu::NavState& x) const noexcept { return Pose{x.R_b_i, x.p_b_i} * T_i_p_; }

CorrectorStatus PoseCorrector::reset(const imu::ImuSample& sample, const StrutLengths& lengths, const Pose& T_b_p_seed,
                                     const imu::ImuBias& bias) {
  if (!sample.f_i.allFinite() || !sample.w_i.allFinite() || !std::isfinite(sample.t)) {
    return CorrectorStatus::NonFinite;
  }
  Pose T_b_p;
  FkSummary fk = forwardKinematics(geometry_, lengths, T_b_p_seed, &T_b_p, options_.fk);
  if (fk.status == FkStatus::NonFinite) return CorrectorStatus::NonFinite;
  if (!fk.converged()) return CorrectorStatus::ImuOnly;
  last_T_fk_ = T_b_p;
  // At rest the encoders read l + flex - sag + backlash: take the modelled flex and sag out.
  const imu::ImuSample cal = calibrated(sample);
  imu::ImuBias b = bias;
  if (!model_.imu.accel_bias.isZero(0.0)) b.b_a = model_.imu.accel_bias;
  if (!model_.imu.gyro_bias.isZero(0.0)) b.b_g = model_.imu.gyro_bias;
  if (model_.flex.enabled() || model_.sag.enabled()) {
    Mat66 J;
    inverseKinematics(geometry_, T_b_p, nullptr, &J);
    // reset is at rest (its precondition): with the stationary updates on, the load is gravity
    // at the FK's attitude, as the held filter predicts it, not the one noisy, biased sample
    const Vec3 f_p =
        options_.stationary_updates ? Vec3(T_b_p.R.transpose() * (-g_b_)) : Vec3(geometry_.T_p_i.R * (cal.f_i - b.b_a));
    const PlatformLoad load =
        platformLoadFromImu(f_p, Vec3::Zero(), Vec3::Zero(), geometry_.T_p_i.p, model_.flex.p_p_cg);
    StrutLengths flex, sag;
    strutFlex(model_.flex, J, load, &flex);
    sagFeedForward(model_.sag, T_b_p_seed, J, g_b_, &sag);
    Pose refined;
    fk = forwardKinematics(geometry_, lengths - flex + sag, T_b_p, &refined, options_.fk);
    if (fk.converged()) T_b_p = refined;
    last_flex_static_ = flex;
    last_sag_ = sag;
  }
  const Pose T_b_i = T_b_p * geometry_.T_p_i;
  StrutFilterState x;
  x.nav.t = sample.t;
  x.nav.R_b_i = T_b_i.R;
  x.nav.p_b_i = T_b_i.p;
  x.bias = b;
  Vec3 sa = Vec3::Constant(options_.ekf.initial_accel_bias_sigma);
  Vec3 sg = Vec3::Constant(options_.ekf.initial_gyro_bias_sigma);
  for (int k = 0; k < 3; ++k) {
    if (model_.sigma.accel_bias[k] > 0.0) sa[k] = model_.sigma.accel_bias[k];
    if (model_.sigma.gyro_bias[k] > 0.0) sg[k] = model_.sigma.gyro_bias[k];
  }
  // The mount rotation is applied, not estimated: its prior uncertainty tilts the IMU axes
  // against the platform, which leaks gravity into the accelerometer as an apparent constant
  // bias of |g| sigma_mount. The bias state must be allowed to take it up, or a low-noise IMU
  // would fight the encoders over a tilt neither can see (its gates then reject them).
  const double leak = g_b_.norm() * model_.sigma.mount_rotation.maxCoeff();
  for (int k = 0; k < 3; ++k) sa[k] = std::hypot(sa[k], leak);
  StrutLengths compliance_sigma = StrutLengths::Zero();
  for (int k = 0; k < 6; ++k) {
    const double mk = model_.flex.mass_over_stiffness[k];
    if (mk > 0.0) compliance_sigma[k] = model_.sigma.mass_over_stiffness[k] / mk;
  }
  compliance_sigma_ = compliance_sigma;
  ekf_.reset(
      x, cal, sa, sg, 0.5 * model_.backlash, complianceInCovariance(options_) ? compliance_sigma : StrutLengths::Zero(),
      options_.time_offset_state ? model_.sigma.time_offset : 0.0,
      AnalysisPriors{compliance_sigma, model_.sigma.p_p_cg, model_.sigma.inertia_over_mass, model_.sigma.damping_time});
  last_raw_ = sample;
  last_good_ = sample;
  last_good2_ = sample;
  last_T_b_p_ = T_b_p;
  last_w_p_ = geometry_.T_p_i.R * (cal.w_i - b.b_g);
  dw_p_.setZero();
  v_b_i_fk_.setZero();
  last_a_i_ = cal.f_i - b.b_a + T_b_i.R.transpose() * g_b_;
  accel_rate_.setZero();
  dw_p_cmd_.setZero();
  last_w_p_cmd_.setZero();
  commanded_attitudes_ = 0;
  flex_rate_.setZero();
  side_.setZero();
  taken_up_.setConstant(false);
  half_play_ = 0.5 * model_.backlash;
  half_play_sigma_ = 0.5 * model_.sigma.backlash;
  last_motor_ = StrutLengths::Zero();
  nis_window_.setConstant(1.0);
  published_correction_.setZero();
  fallback_ = false;
  recovering_ = false;
  consistent_streak_ = 0;
  rejected_streak_ = 0;
  fallback_cycles_ = 0;
  filter_reseeds_ = 0;
  detector_.reset(true);  // at rest (the precondition): the first window tests it
  command_still_ = options_.stationary_settle_time;
  have_last_cmd_ = T_b_p_seed.allFinite();  // the seed is the commanded pose at rest
  last_T_cmd_ = T_b_p_seed;
  stationary_cycles_ = 0;
  last_reading_ = lengths;
  travel_.setZero();
  // the seed is the commanded pose at rest: the motors' reference for the drives' play
  have_commanded_ = false;
  if (T_b_p_seed.allFinite()) {
    Mat66 J_seed;
    const StrutLengths l_seed = inverseKinematics(geometry_, T_b_p_seed, nullptr, &J_seed);
    StrutLengths sag_seed = StrutLengths::Zero();
    if (!sagFeedForward(model_.sag, T_b_p_seed, J_seed, g_b_, &sag_seed) || !sag_seed.allFinite()) sag_seed.setZero();
    if (l_seed.allFinite()) {
      last_commanded_ = l_seed;
      last_motor_ = l_seed + sag_seed;
      have_commanded_ = true;
    }
  }
  period_ = 0.0;
  initialised_ = true;
  return CorrectorStatus::Ok;
}

bool PoseCorrector::playBacklash(int k, double motor_step) noexcept {
  if (motor_step == 0.0) return false;
  const double offset = ekf_.x().backlash[k];
  if (side_[k] != 0) {
    // taken up on side s (offset s h): the motor pushing on (s * step < 0) keeps it there
    if (side_[k] * motor_step < 0.0) return false;
    side_[k] = 0;  // reversal: the motor leaves the stop, the reading freezes
  }
  const double moved = offset - motor_step;
  const double h = half_play_[k];
  if (std::abs(moved) < h) {
    ekf_.shiftBacklash(k, -motor_step);
    // After a reversal the reading is known to stay for 2h: the strut is left out. In the
    // first motion after a reset the offset at rest is unknown (its prior is as wide as the
    // play): the strut stays in with that prior rather than leaving the IMU alone.
    return taken_up_[k];
  }
  // the play is taken up on the other side: the offset is +-h, as uncertain as h is known
  side_[k] = moved > 0.0 ? 1 : -1;
  taken_up_[k] = true;
  ekf_.reseedBacklash(k, side_[k] * h, half_play_sigma_[k]);
  return false;
}

bool PoseCorrector::filterMoreCertain(const Mat66& J, const StrutLengths& variance,
                                      const StrutLengths& dynamic_flex) const noexcept {
  using namespace strut_ekf;
  // The encoder FK's pose covariance: J^-1 (diag(noise) + P_backlash + D P_compliance D) J^-T
  // in (rho, phi) of p, D = diag(flex - sag) (the flex the FK does not take out).
  const Eigen::FullPivLU<Mat66> lu(J);
  if (!lu.isInvertible()) return true;  // no FK covariance to compare with: the NIS decides
  const Mat66 J_inv = lu.inverse();
  const MatS& P = ekf_.covariance();
  Mat66 strut_cov = P.block<6, 6>(kBacklash, kBacklash) +
                    dynamic_flex.asDiagonal() * P.block<6, 6>(kCompliance, kCompliance) * dynamic_flex.asDiagonal();
  strut_cov.diagonal() += variance;
  const Mat66 fk_cov = J_inv * strut_cov * J_inv.transpose();
  // The filter's platform pose covariance (the tangent predictEncoders linearises with).
  const PlatformTangent d = platformTangent(geometry_.T_p_i.R, T_i_p_.p, ekf_.state().R_b_i);
  Eigen::Matrix<double, 6, 9> A = Eigen::Matrix<double, 6, 9>::Zero();
  A.block<3, 3>(0, kTheta) = d.d_rho_d_theta;
  A.block<3, 3>(0, kPos) = d.d_rho_d_p;
  A.block<3, 3>(3, kTheta) = d.d_phi_d_theta;
  const Mat66 filter_cov = A * P.topLeftCorner<9, 9>() * A.transpose();
  return filter_cov.topLeftCorner<3, 3>().trace() <= fk_cov.topLeftCorner<3, 3>().trace() &&
         filter_cov.bottomRightCorner<3, 3>().trace() <= fk_cov.bottomRightCorner<3, 3>().trace();
}

void PoseCorrector::fillHeld(CorrectorOutput* out) const noexcept {
  out->T_b_p_predicted = last_T_b_p_;
  out->T_b_p_fk = last_T_fk_;
  out->T_b_p_filter = last_T_b_p_;
  out->T_b_p_fused = last_T_b_p_;
  out->p_b_tcp = last_T_b_p_.act(geometry_.p_p_tcp);
  out->xi_error.setZero();
  out->strut_corrections.setZero();
  out->struts_used = 0;
  out->nis.setConstant(NAN);
  out->nis_analysis.setConstant(NAN);
  out->nis_window = nis_window_;
  out->backlash = ekf_.x().backlash;
  out->compliance_scale = StrutLengths::Ones() + ekf_.x().compliance;
}

CorrectorStatus PoseCorrector::step(const imu::ImuSample& raw_sample, const StrutLengths& measured_lengths,
                                    const Pose& T_b_p_commanded, CorrectorOutput* out) noexcept {
  if (!initialised_) return CorrectorStatus::NotInitialised;
  CorrectorStatus status = CorrectorStatus::Ok;
  out->t = raw_sample.t;
  out->status_flags = 0;
  out->filter_reseeds = filter_reseeds_;
  out->stationary = false;
  out->stationary_cycles = stationary_cycles_;
  const double dt = raw_sample.t - last_raw_.t;
  if (!(dt > 0.0) || !std::isfinite(raw_sample.t)) {
    fillHeld(out);
    out->status_flags |= 1u << static_cast<unsigned>(CorrectorStatus::BadTimeStep);
    return CorrectorStatus::BadTimeStep;
  }
  if (period_ <= 0.0) period_ = dt;
  double q_scale = 1.0;
  bool reseed = false;
  if (dt > 1.5 * period_) {
    raise(&status, CorrectorStatus::TimeGap, &out->status_flags);
    q_scale = 10.0;
    reseed = dt > options_.max_time_gap;
  }

  // --- IMU sample: validity, saturation, lead (band-limit delay + time offset), calibration
  imu::ImuSample held = last_good_;
  held.t = raw_sample.t;
  const bool imu_finite = raw_sample.f_i.allFinite() && raw_sample.w_i.allFinite();
  if (!imu_finite) {
    raise(&status, CorrectorStatus::ImuFault, &out->status_flags);
    q_scale = std::max(q_scale, 100.0);
  }
  const imu::ImuSample& input = imu_finite ? raw_sample : held;
  bool saturated = false;
  if (options_.accel_range > 0.0 && input.f_i.cwiseAbs().maxCoeff() >= 0.999 * options_.accel_range) saturated = true;
  if (options_.gyro_range > 0.0 && input.w_i.cwiseAbs().maxCoeff() >= 0.999 * options_.gyro_range) saturated = true;
  if (saturated) {
    raise(&status, CorrectorStatus::ImuSaturated, &out->status_flags);
    q_scale = std::max(q_scale, 100.0);
  }
  // The band-limit inverse FIR (imu_band_limit_inverse) reaches only the accelerometer the
  // strapdown integrates: there it makes the platform's in-band vibration right (issue 8's
  // ringing record), while its 3.7 times larger noise gain is integrated away. The gyro and the
  // flex prediction, which take the sample as it is, keep the lead: on the flex the FIR's noise
  // cost the slow moves' hp20 figure, on the gyro it brought nothing (docs/estimator.md,
  // "Band-limit inverse"). A held sample (a non-finite one replaced) and a gap keep the lead.
  const imu::ImuSample sample = calibrated(leadCompensated(input));
  imu::ImuSample nav_sample = sample;
  Vec3 f_i_inverse;
  if (band_limit_inverse_ && imu_finite && bandLimitInverseAccel(input, &f_i_inverse)) {
    nav_sample.f_i = A_accel_ * f_i_inverse;  // calibrated()'s accelerometer part
  }
  last_raw_ = raw_sample;
  if (imu_finite) {
    last_good2_ = last_good_;
    last_good_ = raw_sample;
  }

  // --- frozen encoders: a reading that does not move while its strut is commanded to travel
  StrutLengths lengths = measured_lengths;
  bool frozen = false;
  for (int k = 0; k < 6; ++k) {
    if (measured_lengths[k] != last_reading_[k]) {
      last_reading_[k] = measured_lengths[k];
      travel_[k] = 0.0;
    } else if (options_.frozen_encoder_travel > 0.0 && travel_[k] > options_.frozen_encoder_travel) {
      lengths[k] = std::numeric_limits<double>::quiet_NaN();
      frozen = true;
    }
  }
  if (frozen) raise(&status, CorrectorStatus::StrutSkipped, &out->status_flags);

  // --- encoder-only FK beside the filter (the integrity reference), seeded by its last value
  Pose T_fk;
  const SeededFkResult fk = seededForwardKinematics(geometry_, lengths, last_T_fk_, last_T_b_p_, &T_fk, options_.fk);
  const bool fk_ok = fk.summary.converged() && T_fk.allFinite();
  if (fk_ok) {
    // the IMU's velocity as the encoders see it, for a re-seed while moving
    const Vec3 v = ((T_fk * geometry_.T_p_i).p - (last_T_fk_ * geometry_.T_p_i).p) / dt;
    if (v.allFinite()) v_b_i_fk_ = v;
    last_T_fk_ = T_fk;
  }
  out->fk = fk.summary;
  out->fk_used_fallback = fk.used_fallback;
  out->T_b_p_fk = last_T_fk_;

  // the first-order low-pass of every derivative below (kinematic acceleration, angular
  // acceleration, flex rate)
  const double alpha = dt / (dt + 1.0 / (2.0 * std::numbers::pi * options_.derivative_cutoff_hz));
  double model_accel_density2 = 0.0, model_gyro_density2 = 0.0;
  if (options_.imu_model_correlation_time > 0.0 && !reseed) {
    // What the machine model applies to the IMU but does not estimate, in the strapdown: the
    // mount rotation's prior tilts the kinematic acceleration a_i (sigma_mount |a_i|), the
    // time offset's prior shifts it by sigma_tau |da_i/dt|. Both persist over a whole
    // acceleration, so they enter as a noise of density e sqrt(tau_c): over a phase of
    // length tau_c the velocity variance grows by e^2 tau_c^2, as the systematic error's.
    const Vec3 a_i = nav_sample.f_i - ekf_.bias().b_a + ekf_.state().R_b_i.transpose() * g_b_;
    accel_rate_ += alpha * ((a_i - last_a_i_) / dt - accel_rate_);
    last_a_i_ = a_i;
    const double e =
        model_.sigma.mount_rotation.maxCoeff() * a_i.norm() + model_.sigma.time_offset * accel_rate_.norm();
    if (std::isfinite(e)) model_accel_density2 = e * e * options_.imu_model_correlation_time;
    // the same mount rotation turns the rate about the wrong axes: sigma_mount |w_i|
    const double e_g = model_.sigma.mount_rotation.maxCoeff() * (sample.w_i - ekf_.bias().b_g).norm();
    if (std::isfinite(e_g)) model_gyro_density2 = e_g * e_g * options_.imu_model_correlation_time;
  }
  // --- stationarity: the commanded pose held for the settle time and the IMU's window still
  const bool command_ok = T_b_p_commanded.allFinite();
  const double tol = options_.stationary_command_tolerance;
  const bool command_held = command_ok && have_last_cmd_ && (T_b_p_commanded.p - last_T_cmd_.p).norm() <= tol &&
                            (T_b_p_commanded.R - last_T_cmd_.R).norm() <= std::numbers::sqrt2 * tol;
  command_still_ = command_held ? command_still_ + dt : 0.0;
  if (command_ok) {
    last_T_cmd_ = T_b_p_commanded;
    have_last_cmd_ = true;
  }
  bool stationary = false;
  if (options_.stationary_updates) {
    const unsigned faults = (1u << static_cast<unsigned>(CorrectorStatus::ImuFault)) |
                            (1u << static_cast<unsigned>(CorrectorStatus::ImuSaturated)) |
                            (1u << static_cast<unsigned>(CorrectorStatus::TimeGap));
    if (command_still_ <= 0.0 || (out->status_flags & faults) != 0 || reseed) {
      detector_.reset();
    } else {
      const double rate = std::sqrt(1.0 / dt);  // white noise per sample: density sqrt(rate)
      const bool still = detector_.push(input.f_i / (options_.ekf.accel_noise_density * rate),
                                        input.w_i / (options_.ekf.gyro_noise_density * rate));
      stationary = still && command_still_ >= options_.stationary_settle_time;
    }
  }
  out->stationary = stationary;
  if (stationary) ++stationary_cycles_;
  out->stationary_cycles = stationary_cycles_;

  if (reseed) {
    // Never integrate blindly over a long gap: restart the pose at the encoder FK.
    ekf_.reseedPose(last_T_fk_ * geometry_.T_p_i, raw_sample.t, nav_sample, 10.0 * options_.ekf.initial_rotation_sigma,
                    10.0 * options_.ekf.initial_position_sigma, 1e-2, v_b_i_fk_);
  } else if ((stationary ? ekf_.propagateStationary(nav_sample, options_.stationary_position_walk,
                                                    options_.stationary_rotation_walk)
                         : ekf_.propagate(nav_sample, g_b_, q_scale, model_accel_density2, model_gyro_density2)) !=
             EkfStatus::Ok) {
    fillHeld(out);
    out->T_b_p_fused = last_T_fk_;
    out->p_b_tcp = last_T_fk_.act(geometry_.p_p_tcp);
    out->status_flags |= 1u << static_cast<unsigned>(CorrectorStatus::NonFinite);
    return CorrectorStatus::NonFinite;
  }
  const Pose T_pred = platformFromImu(ekf_.state());
  out->T_b_p_predicted = T_pred;

  // --- the commanded pose: sag feed-forward, the drives' play (backlash dead band)
  Eigen::Matrix<bool, 6, 1> in_deadband = Eigen::Matrix<bool, 6, 1>::Constant(false);
  StrutLengths l_commanded = last_commanded_;
  Mat66 J_cmd;
  if (command_ok) {
    l_commanded = inverseKinematics(geometry_, T_b_p_commanded, nullptr, &J_cmd);
    StrutLengths sag;
    if (sagFeedForward(model_.sag, T_b_p_commanded, J_cmd, g_b_, &sag) && sag.allFinite()) last_sag_ = sag;
    const StrutLengths motor = l_commanded + last_sag_;
    if (have_commanded_) {
      for (int k = 0; k < 6; ++k) {
        const double d = l_commanded[k] - last_commanded_[k];
        travel_[k] += std::abs(d);
        if (model_.backlash[k] > 0.0) in_deadband[k] = playBacklash(k, motor[k] - last_motor_[k]);
      }
    }
    last_motor_ = motor;
    last_commanded_ = l_commanded;
    have_commanded_ = true;
  } else {
    raise(&status, CorrectorStatus::CommandNonFinite, &out->status_flags);
  }
  out->sag = last_sag_;

  // --- strut flex the IMU predicts (bias-corrected, lever arm to the CoM, torque, damping)
  const StrutFilterState& x = ekf_.x();
  const Mat3& R_p_i = geometry_.T_p_i.R;
  const Vec3 w_p = R_p_i * (sample.w_i - x.bias.b_g);
  dw_p_ += alpha * ((w_p - last_w_p_) / dt - dw_p_);
  last_w_p_ = w_p;
  // the commanded attitude's angular acceleration in p: w = Log(R_prev^T R) / dt; a step beyond
  // the gyro's range (a jump, not a motion) restarts the differences instead of entering them
  if (command_ok) {
    const Vec3 w_cmd = logSO3(last_R_b_p_cmd_.transpose() * T_b_p_commanded.R) / dt;
    const bool plausible = w_cmd.allFinite() && (!(options_.gyro_range > 0.0) || w_cmd.norm() < options_.gyro_range);
    commanded_attitudes_ = !plausible ? 1 : std::min(commanded_attitudes_ + 1, 3);
    if (commanded_attitudes_ == 3) dw_p_cmd_ += alpha * ((w_cmd - last_w_p_cmd_) / dt - dw_p_cmd_);
    if (commanded_attitudes_ >= 2) last_w_p_cmd_ = w_cmd;
    last_R_b_p_cmd_ = T_b_p_commanded.R;
  } else {  // no commanded attitude: the differences restart, the last acceleration fades
    commanded_attitudes_ = 0;
    dw_p_cmd_ *= 1.0 - alpha;
  }
  const Vec3& dw_p = options_.angular_acceleration_from_gyro ? dw_p_ : dw_p_cmd_;
  StrutLoadInput load;
  load.sag = last_sag_;
  StrutLengths variance = StrutLengths::Constant(options_.strut_length_sigma * options_.strut_length_sigma);
  // the consider analysis's white noise: the filter's, less the compliance prior it adds as
  // noise (the analysis carries the compliance errors themselves)
  StrutLengths compliance_noise = StrutLengths::Zero();
  // and the white noise the lead adds to the flex's sample (below), which only the analysis carries
  StrutLengths lead_noise = StrutLengths::Zero();
  Mat66 J;
  inverseKinematics(geometry_, T_pred, nullptr, &J);
  if (model_.flex.enabled()) {
    // At rest the load is gravity alone, R_b_p^T (-g_b) at the filter's attitude: the static
    // flex follows neither the accelerometer's noise nor its bias (d flex / d b_a = 0).
    const PlatformLoad pl = stationary ? platformLoadFromImu(T_pred.R.transpose() * (-g_b_), Vec3::Zero(), Vec3::Zero(),
                                                             geometry_.T_p_i.p, model_.flex.p_p_cg)
                                       : platformLoadFromImu(R_p_i * (sample.f_i - x.bias.b_a), w_p, dw_p,
                                                             geometry_.T_p_i.p, model_.flex.p_p_cg);
    StrutLengths flex_static;
    bool flex_ok = strutFlex(model_.flex, J, pl, &flex_static) && flex_static.allFinite();
    // the CoM's and the inertia's priors enter the consider analysis through the flex's
    // sensitivities to them
    if (options_.consider_analysis && !(strutFlexCgJacobian(model_.flex, J, pl, &load.d_flex_d_cg) &&
                                        strutFlexInertiaJacobian(model_.flex, J, pl, &load.d_flex_d_inertia))) {
      load.d_flex_d_cg.setZero();
      load.d_flex_d_inertia.setZero();
    }
    if (stationary) {
      load.d_flex_d_accel_bias.setZero();
    } else {
      flex_ok = flex_ok && strutFlexAccelJacobian(model_.flex, J, R_p_i, &load.d_flex_d_accel_bias);
    }
    if (flex_ok) {
      flex_rate_ += alpha * ((flex_static - last_flex_static_) / dt - flex_rate_);
      last_flex_static_ = flex_static;
      // spring-damper: k x + c x' = F, so x = F/k - (c/k) d/dt(F/k) to first order
      load.flex = flex_static - model_.flex.damping_time.cwiseProduct(flex_rate_);
      load.d_flex_d_damping = -flex_rate_;  // the damping's prior, in the analysis
      // the accelerometer's white noise per sample, through the flex model
      const double s_f = stationary ? 0.0 : options_.ekf.accel_noise_density * std::sqrt(1.0 / dt);
      // what the machine model applies but does not estimate enters with its prior: the mount
      // rotation tilts the specific force, the lever arm moves it, the time offset shifts the
      // flex in time (all first order)
      const double s_mount = stationary ? 0.0 : model_.sigma.mount_rotation.maxCoeff() * pl.f_p_cg.norm();
      const double s_lever = model_.sigma.lever_arm.maxCoeff() * (dw_p.norm() + w_p.squaredNorm());
      const double s_accel2 = s_f * s_f + s_mount * s_mount + s_lever * s_lever;
      variance += s_accel2 * load.d_flex_d_accel_bias.rowwise().squaredNorm();
      if (options_.consider_analysis && lead_ != 0.0 && !stationary) {
        // the flex's sample is lead-compensated, f + k (f - f_prev) with k = lead / dt: its white
        // noise per sample is (1 + k)^2 + k^2 times the sensor's (which the sensor adds after
        // its band limit: white). Not in the filter's variance (its gains, hence every estimate,
        // stay as they are); the strapdown integrates the same sample, where the lead's noise
        // telescopes (k n_j - k n_(j-1) summed) and the white density stays right.
        const double k_lead = lead_ / dt;
        const double excess = (1.0 + k_lead) * (1.0 + k_lead) + k_lead * k_lead - 1.0;
        lead_noise = excess * s_f * s_f * load.d_flex_d_accel_bias.rowwise().squaredNorm();
      }
      if (!options_.time_offset_state) variance += (model_.sigma.time_offset * flex_rate_).cwiseAbs2();
      if (!complianceInCovariance(options_)) {
        // the compliance's prior uncertainty enters as noise of the dynamic flex it scales
        compliance_noise = compliance_sigma_.cwiseProduct(load.flex - last_sag_).cwiseAbs2();
        variance += compliance_noise;
      }
      if (saturated) variance += (model_.flex.mass_over_stiffness * options_.accel_range).cwiseAbs2();
      Eigen::Matrix<double, 6, 3> d_flex_d_force;
      if (options_.process_force_sigma > 0.0 &&
          strutFlexToolForceJacobian(model_.flex, J, T_pred.R, geometry_.p_p_tcp, model_.sag.mass, &d_flex_d_force)) {
        // a stated process force: its flex is not the inertial one (white, per strut)
        variance += options_.process_force_sigma * options_.process_force_sigma *
                    d_flex_d_force.rowwise().squaredNorm().transpose();
      }
    } else {
      raise(&status, CorrectorStatus::SingularJacobian, &out->status_flags);
      load = StrutLoadInput{};
      load.sag = last_sag_;
      variance *= 1e6;  // the flex is unknown: the encoders barely count
    }
  }

  Vec6 twist_p = Vec6::Zero();
  if (options_.time_offset_state) {
    // the readings' rate now: J times the platform twist in p (the p origin's velocity and the
    // rate), plus the flex rate: what a residual IMU lag tau shifts them by, per second
    const Vec3 w_i = sample.w_i - x.bias.b_g;
    const Vec3 v_b_p = x.nav.v_b_i + x.nav.R_b_i * w_i.cross(T_i_p_.p);
    twist_p << T_pred.R.transpose() * v_b_p, w_p;
    const StrutLengths rate = J * twist_p + (model_.flex.enabled() ? flex_rate_ : StrutLengths::Zero());
    if (rate.allFinite()) load.reading_rate = rate;
  }

  // --- six scalar updates; a strut crossing its dead band reads a frozen value that says
  // nothing of the moving platform: it is left out (normal operation, no status)
  int deadband = 0;
  for (int k = 0; k < 6; ++k) {
    in_deadband[k] = in_deadband[k] && std::isfinite(lengths[k]);
    if (in_deadband[k]) {
      lengths[k] = std::numeric_limits<double>::quiet_NaN();
      ++deadband;
    }
  }
  // the analysis's white noise: the filter's, less the compliance prior it adds as noise and,
  // when the analysis carries the quantisation as its own correlated error, less that
  const double quantisation2 = options_.encoder_resolution * options_.encoder_resolution / 12.0;
  const StrutLengths analysis_variance =
      ((variance - compliance_noise).array() - quantisation2).cwiseMax(0.0) + lead_noise.array();
  out->struts_used = ekf_.updateStruts(geometry_, lengths, variance, load, &out->nis, stationary, &analysis_variance,
                                       &out->nis_analysis);
  ekf_.clampBacklash(half_play_ + 3.0 * half_play_sigma_);
  for (int k = 0; k < 6; ++k) {
    if (side_[k] == 0) continue;  // taken up: the offset is the half play, learned here
    half_play_[k] = std::max(0.0, side_[k] * ekf_.x().backlash[k]);
    half_play_sigma_[k] = std::sqrt(ekf_.covariance()(strut_ekf::kBacklash + k, strut_ekf::kBacklash + k));
  }
  if (stationary) {
    // at rest: zero velocity, and the IMU sample (without the lead, which adds only noise
    // here) as a measurement of its biases and of the attitude
    const double rate = std::sqrt(1.0 / dt);
    ekf_.updateStationary(calibrated(input), g_b_, options_.stationary_velocity_sigma,
                          options_.ekf.gyro_noise_density * rate, options_.ekf.accel_noise_density * rate);
  }
  int skipped = 0, rejected = 0;  // skipped: left out for a cause (a NaN, a frozen encoder), not the dead band
  for (int k = 0; k < 6; ++k) {
    const double nis = out->nis[k];
    if (!std::isfinite(nis)) {
      if (!in_deadband[k]) ++skipped;
      continue;
    }
    if (nis > options_.strut_gate_chi2) ++rejected;
    // windowed average (exponential, window nis_window), one outlier counts at most 100
    nis_window_[k] += (std::min(nis, 100.0) - nis_window_[k]) / static_cast<double>(options_.nis_window);
  }
  if (out->struts_used == 0 && deadband == 6) {
    // every strut inside its dead band (the first micrometres after a start or reversal)
  } else if (out->struts_used == 0) {
    raise(&status, skipped + deadband == 6 ? CorrectorStatus::ImuOnly : CorrectorStatus::MeasurementRejected,
          &out->status_flags);
  } else if (skipped + rejected > 0) {
    raise(&status, CorrectorStatus::StrutSkipped, &out->status_flags);
  }
  out->nis_window = nis_window_;
  out->ekf_update = out->struts_used > 0 ? EkfStatus::Ok : EkfStatus::Rejected;
  out->strut_flex = load.flex + ekf_.x().compliance.cwiseProduct(load.flex - load.sag);
  out->backlash = ekf_.x().backlash;
  out->compliance_scale = StrutLengths::Ones() + ekf_.x().compliance;

  // --- integrity: publish the filter only while its innovations are consistent
  // the navigation state lags by the residual time offset: the platform now is ahead of it
  Pose T_filter = platformFromImu(ekf_.state());
  if (options_.time_offset_state && twist_p.allFinite()) T_filter = retract(T_filter, ekf_.x().time_offset * twist_p);
  out->T_b_p_filter = T_filter;
  bool consistent = (nis_window_.array() < options_.nis_threshold).all() && T_filter.allFinite();
  if (options_.publish_when_more_certain && consistent)
    consistent = filterMoreCertain(J, variance, load.flex - load.sag);
  if (consistent) {
    ++consistent_streak_;
  } else {
    consistent_streak_ = 0;
    fallback_ = true;
  }
  if (fallback_ && consistent_streak_ >= options_.recover_cycles) fallback_ = false;
  if (fallback_) recovering_ = true;
  rejected_streak_ = (out->struts_used == 0 && rejected > 0) ? rejected_streak_ + 1 : 0;
  fallback_cycles_ = fallback_ ? fallback_cycles_ + 1 : 0;
  if (fk_ok && (rejected_streak_ >= options_.relock_cycles || fallback_cycles_ >= options_.max_fallback_cycles)) {
    // Locked out: the prediction is so far off that every gate rejects the encoders that
    // would correct it. Re-seed the pose at the encoder FK with inflated uncertainty and
    // restart the consistency window; the published pose stays the bounded fallback until
    // the filter has been consistent for recover_cycles again.
    ekf_.reseedPose(last_T_fk_ * geometry_.T_p_i, raw_sample.t, nav_sample, 10.0 * options_.ekf.initial_rotation_sigma,
                    10.0 * options_.ekf.initial_position_sigma, 1e-2, v_b_i_fk_);
    nis_window_.setConstant(1.0);
    rejected_streak_ = 0;
    fallback_cycles_ = 0;
    consistent_streak_ = 0;
    out->filter_reseeds = ++filter_reseeds_;
  }
  const Vec6 target = T_filter.allFinite() ? poseError(last_T_fk_, T_filter) : published_correction_;
  bool publish_filter = !recovering_ && T_filter.allFinite();
  Pose published = T_filter;
  if (publish_filter) {
    published_correction_ = target;
  } else {
    // encoder FK + a bounded correction that moves at most fallback_rate per second
    Vec6 goal = target;
    if (fallback_) {
      goal.head<3>() = clampNorm(target.head<3>(), options_.fallback_max_position);
      goal.tail<3>() = clampNorm(target.tail<3>(), options_.fallback_max_rotation);
    }
    const double step_limit = options_.fallback_rate * dt;
    const Vec6 wanted = goal - published_correction_;
    Vec6 delta;
    delta << clampNorm(wanted.head<3>(), step_limit), clampNorm(wanted.tail<3>(), step_limit);
    published_correction_ += delta;
    if (fallback_) {  // bounded at once, rate-limited within the bound
      published_correction_.head<3>() = clampNorm(published_correction_.head<3>(), options_.fallback_max_position);
      published_correction_.tail<3>() = clampNorm(published_correction_.tail<3>(), options_.fallback_max_rotation);
    }
    if (!fallback_ && delta == wanted && T_filter.allFinite()) {
      recovering_ = false;  // back on the filter without a jump
      publish_filter = true;
      published_correction_ = target;
    } else {
      published = retract(last_T_fk_, published_correction_);
      raise(&status, CorrectorStatus::EncoderFallback, &out->status_flags);
    }
  }
  out->fused_published = publish_filter;
  out->T_b_p_fused = published;
  out->p_b_tcp = published.act(geometry_.p_p_tcp);

  // --- pose error and strut corrections (clamped, not zeroed)
  if (command_ok) {
    out->xi_error = poseError(T_b_p_commanded, published);
    out->strut_corrections = inverseKinematics(geometry_, retract(T_b_p_commanded, -out->xi_error)) - l_commanded;
  } else {
    out->xi_error.setZero();
    out->strut_corrections.setZero();
  }
  if (!out->strut_corrections.allFinite() || !published.allFinite()) {
    fillHeld(out);
    out->status_flags |= 1u << static_cast<unsigned>(CorrectorStatus::NonFinite);
    return CorrectorStatus::NonFinite;
  }
  const double largest = out->strut_corrections.cwiseAbs().maxCoeff();
  if (largest > options_.max_strut_correction) {
    out->strut_corrections *= options_.max_strut_correction / largest;
    raise(&status, CorrectorStatus::CorrectionClamped, &out->status_flags);
  }
  last_T_b_p_ = published;
  return status;
}

}  // namespace hexapose::fusion
