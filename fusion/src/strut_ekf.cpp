#include "hexapose/fusion/strut_ekf.hpp"

#include <cmath>

#include "hexapose/core/option_checks.hpp"
#include "hexapose/kinematics/inverse.hpp"

namespace hexapose::fusion {
using namespace strut_ekf;

StrutFilterState retract(const StrutFilterState& x, const VecS& dx) noexcept {
  StrutFilterState y = x;
  y.nav.R_b_i = x.nav.R_b_i * expSO3(dx.segment<3>(kTheta));
  y.nav.v_b_i += dx.segment<3>(kVel);
  y.nav.p_b_i += dx.segment<3>(kPos);
  y.bias.b_a += dx.segment<3>(kAccelBias);
  y.bias.b_g += dx.segment<3>(kGyroBias);
  y.backlash += dx.segment<6>(kBacklash);
  y.compliance += dx.segment<6>(kCompliance);
  y.time_offset += dx[kTimeOffset];
  return y;
}

PlatformTangent platformTangent(const Mat3& R_p_i, const Vec3& p_i_p, const Mat3& R_b_i) noexcept {
  return {-R_p_i * hat(p_i_p), R_p_i * R_b_i.transpose(), R_p_i};
}

void predictEncoders(const Geometry& geometry, const StrutFilterState& x, const StrutLoadInput& load, StrutLengths* z,
                     StrutJacobian* H) noexcept {
  const Pose T_b_i{x.nav.R_b_i, x.nav.p_b_i};
  const Pose T_i_p = geometry.T_p_i.inverse();
  const Pose T_b_p = T_b_i * T_i_p;
  Mat66 J;
  const StrutLengths l = inverseKinematics(geometry, T_b_p, nullptr, &J);
  // c_k scales the flex beyond the controller's static compensation (flex - sag): at rest an
  // error of the compliance looks exactly like a pose offset (unobservable without motion),
  // so it is left to the pose there, as the encoders do.
  const StrutLengths dynamic = load.flex - load.sag;
  *z = l + load.flex + x.compliance.cwiseProduct(dynamic) - load.sag + x.backlash + x.time_offset * load.reading_rate;
  if (H == nullptr) return;
  const PlatformTangent d = platformTangent(geometry.T_p_i.R, T_i_p.p, x.nav.R_b_i);
  H->setZero();
  H->middleCols<3>(kTheta) = J.leftCols<3>() * d.d_rho_d_theta + J.rightCols<3>() * d.d_phi_d_theta;
  H->middleCols<3>(kPos) = J.leftCols<3>() * d.d_rho_d_p;
  // flex is predicted from f - b_a: d flex / d b_a = -d flex / d f.
  const StrutLengths scale = StrutLengths::Ones() + x.compliance;
  H->middleCols<3>(kAccelBias) = -(scale.asDiagonal() * load.d_flex_d_accel_bias);
  H->middleCols<6>(kBacklash).setIdentity();
  H->middleCols<6>(kCompliance) = dynamic.asDiagonal();
  H->col(kTimeOffset) = load.reading_rate;
}

bool StrutEkfOptions::isValid(std::string* why) const {
  return HEXAPOSE_OPTION_NESTED(nav) && HEXAPOSE_OPTION_NON_NEGATIVE(backlash_random_walk) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(compliance_random_walk) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(time_offset_random_walk) && HEXAPOSE_OPTION_POSITIVE(strut_gate_chi2) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(analysis_quantisation);
}

StrutEkf::StrutEkf(const StrutEkfOptions& options) : options_(options) {
  requireValid(options, "StrutEkfOptions");
  consider_.setConstant(false);
  if (options_.consider_compliance) consider_.segment<6>(kCompliance).setConstant(true);
  if (options_.consider_backlash) consider_.segment<6>(kBacklash).setConstant(true);
  any_consider_ = consider_.any();
}

void StrutEkf::reset(const StrutFilterState& x, const imu::ImuSample& sample, const Vec3& accel_bias_sigma,
                     const Vec3& gyro_bias_sigma, const StrutLengths& backlash_sigma,
                     const StrutLengths& compliance_sigma, double time_offset_sigma, const AnalysisPriors& analysis) {
  x_ = x;
  last_sample_ = sample;
  VecS sigma;
  const EkfOptions& o = options_.nav;
  sigma << Vec3::Constant(o.initial_rotation_sigma), Vec3::Constant(o.initial_velocity_sigma),
      Vec3::Constant(o.initial_position_sigma), accel_bias_sigma, gyro_bias_sigma, backlash_sigma, compliance_sigma,
      time_offset_sigma;
  P_ = sigma.cwiseProduct(sigma).asDiagonal();
  if (options_.consider_analysis) {
    // the compliance errors' prior is in the analysis whether or not the filter carries it
    P_true_.setZero();
    P_true_.topLeftCorner<kStates, kStates>() = P_;
    const double quantisation2 = options_.analysis_quantisation * options_.analysis_quantisation / 12.0;
    for (int k = 0; k < 6; ++k) {
      const int i = kCompliance + k;
      P_true_(i, i) = std::max(P_(i, i), analysis.compliance[k] * analysis.compliance[k]);
      P_true_(kAnalysisDamping + k, kAnalysisDamping + k) = analysis.damping[k] * analysis.damping[k];
      P_true_(kAnalysisQuantisation + k, kAnalysisQuantisation + k) = quantisation2;
    }
    for (int k = 0; k < 3; ++k) {
      P_true_(kAnalysisCg + k, kAnalysisCg + k) = analysis.cg[k] * analysis.cg[k];
      P_true_(kAnalysisInertia + k, kAnalysisInertia + k) = analysis.inertia[k] * analysis.inertia[k];
    }
  }
  have_z_pred_ = false;
  last_z_.setConstant(NAN);
  last_d2_ = 0.0;
  Phi_.setIdentity();
  x_prior_ = x_;
  P_prior_ = P_;
}

template <int N>
void StrutEkf::propagateCovariance(Eigen::Matrix<double, N, N>* P_out, double dt, double qa, double qg) const noexcept {
  Eigen::Matrix<double, N, N>& P = *P_out;
  const MatNav& Phi = Phi_;
  // P <- Phi P Phi^T with Phi = I + A, A nonzero in five 3x3 blocks only (above; the parameter
  // blocks are random walks, Phi = I there): first N = P Phi^T = P + P A^T (the theta, v, p
  // columns change), then Phi N = N + A N (the same rows), each a kStates x 3 by 3x3 product.
  // The dense 15x15 form went through Eigen's blocked GEMM: 36 k instructions per call
  // (callgrind).
  const Mat3 A_tt = Phi.block<3, 3>(kTheta, kTheta) - Mat3::Identity();
  const Mat3 A_vt = Phi.block<3, 3>(kVel, kTheta);
  const Mat3 A_va = Phi.block<3, 3>(kVel, kAccelBias);
  {
    const Eigen::Matrix<double, N, 3> P_t = P.template middleCols<3>(kTheta), P_v = P.template middleCols<3>(kVel);
    P.template middleCols<3>(kTheta) += P_t * A_tt.transpose() - dt * P.template middleCols<3>(kGyroBias);
    P.template middleCols<3>(kVel) += P_t * A_vt.transpose() + P.template middleCols<3>(kAccelBias) * A_va.transpose();
    P.template middleCols<3>(kPos) += dt * P_v;
  }
  {
    const Eigen::Matrix<double, 3, N> N_t = P.template middleRows<3>(kTheta), N_v = P.template middleRows<3>(kVel);
    P.template middleRows<3>(kTheta) += A_tt * N_t - dt * P.template middleRows<3>(kGyroBias);
    P.template middleRows<3>(kVel) += A_vt * N_t + A_va * P.template middleRows<3>(kAccelBias);
    P.template middleRows<3>(kPos) += dt * N_v;
  }
  for (int k = 0; k < 3; ++k) {
    P(kTheta + k, kTheta + k) += qg;
    P(kVel + k, kVel + k) += qa;
  }
}

EkfStatus StrutEkf::propagate(const imu::ImuSample& sample, const Vec3& g_b, double q_scale,
                              double model_accel_density2, double model_gyro_density2) noexcept {
  imu::NavState next;
  const imu::StrapdownStatus s = imu::strapdownStep(x_.nav, last_sample_, sample, g_b, &next, x_.bias);
  if (s == imu::StrapdownStatus::NonFinite) return EkfStatus::NonFinite;
  if (s != imu::StrapdownStatus::Ok) return EkfStatus::BadTimeStep;
  const double dt = sample.t - last_sample_.t;
  const Vec3 w = 0.5 * (sample.w_i + last_sample_.w_i) - x_.bias.b_g;
  const Vec3 f = 0.5 * (sample.f_i + last_sample_.f_i) - x_.bias.b_a;
  const Mat3& R = x_.nav.R_b_i;
  using Mat15 = MatNav;
  Mat15& Phi = Phi_;
  Phi.setIdentity();
  Phi.block<3, 3>(kTheta, kTheta) -= hat(w) * dt;
  Phi.block<3, 3>(kTheta, kGyroBias) = -Mat3::Identity() * dt;
  Phi.block<3, 3>(kVel, kTheta) = -R * hat(f) * dt;
  Phi.block<3, 3>(kVel, kAccelBias) = -R * dt;
  Phi.block<3, 3>(kPos, kVel) = Mat3::Identity() * dt;
  const EkfOptions& o = options_.nav;
  const double qa = (q_scale * o.accel_noise_density * o.accel_noise_density + model_accel_density2) * dt;
  const double qg = (q_scale * o.gyro_noise_density * o.gyro_noise_density + model_gyro_density2) * dt;
  propagateCovariance(&P_, dt, qa, qg);
  if (options_.consider_analysis) propagateCovariance(&P_true_, dt, qa, qg);
  addParameterWalks(dt);
  x_.nav = next;
  last_sample_ = sample;
  return EkfStatus::Ok;
}

// The random walks of the states that are parameters (IMU biases, backlash, compliance, time
// offset), the same whether the filter propagates or holds at rest.
void StrutEkf::addParameterWalks(double dt) noexcept {
  walkParameters(&P_, dt, true);
  // the analysis's process noise is the truth's: the IMU biases walk, the machine's parameters
  // (backlash, compliance, time offset) are constants whose walks only keep the filter's gains open
  if (options_.consider_analysis) walkParameters(&P_true_, dt, false);
}

template <int N>
void StrutEkf::walkParameters(Eigen::Matrix<double, N, N>* P_out, double dt, bool with_parameter_walks) const noexcept {
  Eigen::Matrix<double, N, N>& P = *P_out;
  const EkfOptions& o = options_.nav;
  const double qba = o.accel_bias_random_walk * o.accel_bias_random_walk * dt;
  const double qbg = o.gyro_bias_random_walk * o.gyro_bias_random_walk * dt;
  for (int k = 0; k < 3; ++k) {
    P(kAccelBias + k, kAccelBias + k) += qba;
    P(kGyroBias + k, kGyroBias + k) += qbg;
  }
  if (!with_parameter_walks) return;
  const double qb = options_.backlash_random_walk * options_.backlash_random_walk * dt;
  const double qc = options_.compliance_random_walk * options_.compliance_random_walk * dt;
  for (int k = 0; k < 6; ++k) {
    P(kBacklash + k, kBacklash + k) += qb;
    P(kCompliance + k, kCompliance + k) += qc;
  }
  P(kTimeOffset, kTimeOffset) += options_.time_offset_random_walk * options_.time_offset_random_walk * dt;
}

EkfStatus StrutEkf::propagateStationary(const imu::ImuSample& sample, double position_walk,
                                        double rotation_walk) noexcept {
  const double dt = sample.t - last_sample_.t;
  if (!(dt > 0.0) || !std::isfinite(dt)) return EkfStatus::BadTimeStep;
  Phi_.setIdentity();
  const double qp = position_walk * position_walk * dt;
  const double qr = rotation_walk * rotation_walk * dt;
  for (int k = 0; k < 3; ++k) {
    P_(kTheta + k, kTheta + k) += qr;
    P_(kPos + k, kPos + k) += qp;
    // not in the analysis: the truth at rest is held (the detector's premise); the walks only
    // keep the filter's gains open
  }
  addParameterWalks(dt);
  x_.nav.t = sample.t;
  last_sample_ = sample;
  return EkfStatus::Ok;
}

bool StrutEkf::scalarUpdate(const RowS& h, double r, double variance, const ConsiderMask& consider) noexcept {
  VecS PHt = VecS::Zero();
  for (int j = 0; j < kStates; ++j) {
    if (h[j] != 0.0) PHt += P_.col(j) * h[j];
  }
  const double S = h.dot(PHt) + variance;
  if (!(S > 0.0) || !std::isfinite(S) || !std::isfinite(r)) return false;
  VecS K = PHt / S;
  for (int j = 0; j < kStates; ++j) {
    if (consider[j]) K[j] = 0.0;
  }
  for (int j = 0; j < kStates; ++j) {
    if (consider[j]) {
      P_.col(j) -= K * PHt[j];
    } else {
      P_.col(j) -= PHt * K[j];
    }
  }
  if (options_.consider_analysis) {
    VecA PHt_true;
    RowA h_true;
    h_true.setZero();
    h_true.head<kStates>() = h;
    const double S_true = analysisInnovationVariance(h_true, variance, &PHt_true);
    josephUpdate(K, PHt_true, S_true);
  }
  x_ = retract(x_, K * r);
  return true;
}

double StrutEkf::analysisInnovationVariance(const RowA& h, double variance, VecA* PHt) const noexcept {
  PHt->setZero();
  for (int j = 0; j < kAnalysisStates; ++j) {
    if (h[j] != 0.0) *PHt += P_true_.col(j) * h[j];
  }
  return h.dot(*PHt) + variance;
}

void StrutEkf::josephUpdate(const VecS& K_states, const VecA& PHt, double S) noexcept {
  // P <- (I - K h) P (I - K h)^T + K R K^T = P - K (P h^T)^T - (P h^T) K^T + K S K^T with the
  // filter's gain K, whatever it is (optimal for the filter's model, not for the true one):
  // the covariance of the error the update leaves, column by column. Symmetric term by term;
  // the rounding's asymmetry is mirrored away at the end of the batch (mirrorAnalysis: a
  // lower-triangle-only update with dynamic segments had cost more than it saved, 110 k against
  // 107 k instructions per step, callgrind on hexapod-100mm).
  VecA K;       // the analysis's own parameters are never moved
  K.setZero();  // the padding too
  K.head<kStates>() = K_states;
  for (int j = 0; j < kAnalysisStates; ++j) {
    if (K[j] == 0.0 && PHt[j] == 0.0) continue;  // a state neither moved nor correlated
    P_true_.col(j) += K * (S * K[j] - PHt[j]) - PHt * K[j];
  }
}

void StrutEkf::decorrelateQuantisation(const StrutLengths& z_pred, const StrutLengths& z) noexcept {
  // e_k' = rho_k e_k + sqrt(1 - rho_k^2) sigma_q w_k: the error keeps its variance sigma_q^2 =
  // resolution^2 / 12, and its correlation with everything else (the pose that fitted it) fades
  // as the strut moves off the count it read.
  const double resolution = options_.analysis_quantisation;
  const double sigma2 = resolution * resolution / 12.0;
  for (int k = 0; k < 6; ++k) {
    // the strut's motion: the reading's own change where there are two readings (a count that
    // stands is one error, whatever the filter's noisy prediction does: from the prediction the
    // IMU noise of a platform settling after a move decorrelated it in a few hundred cycles,
    // and the pose the rest hold then fitted to it looked uncorrelated, rest NIS 0.2 not 1),
    // else the change the filter predicts the motion makes, from the last posterior's readings
    const bool two_readings = std::isfinite(z[k]) && std::isfinite(last_z_[k]);
    const double dz = two_readings ? z[k] - last_z_[k] : have_z_pred_ ? z_pred[k] - last_z_pred_[k] : 0.0;
    const double rho = std::isfinite(dz) ? std::exp(-std::abs(dz) / resolution) : 0.0;
    if (rho == 1.0) continue;
    const int i = kAnalysisQuantisation + k;
    P_true_.row(i) *= rho;
    P_true_.col(i) *= rho;
    P_true_(i, i) += (1.0 - rho * rho) * sigma2;
  }
}

void StrutEkf::mirrorAnalysis() noexcept {
  for (int j = 1; j < kAnalysisStates; ++j) {
    for (int i = 0; i < j; ++i) P_true_(i, j) = P_true_(j, i);
  }
}

int StrutEkf::updateStationary(const imu::ImuSample& sample, const Vec3& g_b, double velocity_sigma, double gyro_sigma,
                               double accel_sigma) noexcept {
  int used = 0;
  RowS h;
  if (velocity_sigma > 0.0) {  // ZUPT: 0 = v_b_i + n
    for (int k = 0; k < 3; ++k) {
      h.setZero();
      h[kVel + k] = 1.0;
      used += scalarUpdate(h, -x_.nav.v_b_i[k], velocity_sigma * velocity_sigma, consider_) ? 1 : 0;
    }
  }
  if (gyro_sigma > 0.0) {  // ZARU: w = b_g + n
    for (int k = 0; k < 3; ++k) {
      h.setZero();
      h[kGyroBias + k] = 1.0;
      used += scalarUpdate(h, sample.w_i[k] - x_.bias.b_g[k], gyro_sigma * gyro_sigma, consider_) ? 1 : 0;
    }
  }
  if (accel_sigma > 0.0) {  // f = R^T (-g) + b_a + n; R Exp(dtheta): d f / d dtheta = [R^T (-g)]x
    // Only the bias moves (every other state a consider state of this update): the attitude's
    // uncertainty enters the gain, but a tilt the encoders measure a thousand times better is
    // not pulled by this bias-contaminated one, directly or through its correlations.
    ConsiderMask consider = ConsiderMask::Constant(true);
    consider.segment<3>(kAccelBias).setConstant(false);
    for (int k = 0; k < 3; ++k) {
      const Vec3 u = x_.nav.R_b_i.transpose() * (-g_b);
      const Mat3 U = hat(u);
      h.setZero();
      h.segment<3>(kTheta) = U.row(k);
      h[kAccelBias + k] = 1.0;
      used += scalarUpdate(h, sample.f_i[k] - u[k] - x_.bias.b_a[k], accel_sigma * accel_sigma, consider) ? 1 : 0;
    }
  }
  P_ = 0.5 * (P_ + P_.transpose());
  if (options_.consider_analysis) mirrorAnalysis();
  return used;
}

int StrutEkf::updateStruts(const Geometry& geometry, const StrutLengths& z, const StrutLengths& variance,
                           const StrutLoadInput& load, StrutLengths* nis, bool hold_backlash,
                           const StrutLengths* analysis_variance, StrutLengths* analysis_nis) noexcept {
  ConsiderMask consider = consider_;
  if (hold_backlash) consider.segment<6>(kBacklash).setConstant(true);
  const bool any_consider = any_consider_ || hold_backlash;
  if (options_.keep_prior) {
    x_prior_ = x_;
    P_prior_ = P_;
  }
  StrutLengths z_pred;
  StrutJacobian H;
  predictEncoders(geometry, x_, load, &z_pred, &H);
  const bool quantisation = options_.consider_analysis && options_.analysis_quantisation > 0.0;
  // at rest (hold_backlash) the readings stand: the quantisation errors keep (rho = 1)
  if (quantisation && !hold_backlash) decorrelateQuantisation(z_pred, z);
  for (int k = 0; k < 6; ++k) {
    if (std::isfinite(z[k])) last_z_[k] = z[k];  // a strut left out keeps its last reading
  }
  // Sequential scalar updates linearised at the prior: the residual of strut k is corrected
  // by the state change of the struts before it (exact for the linearised model).
  VecS dx = VecS::Zero();
  int used = 0;
  last_d2_ = 0.0;
  for (int k = 0; k < 6; ++k) {
    (*nis)[k] = NAN;
    if (analysis_nis != nullptr) (*analysis_nis)[k] = NAN;
    if (!std::isfinite(z[k]) || !(variance[k] > 0.0) || !std::isfinite(variance[k]) || !std::isfinite(z_pred[k])) {
      continue;
    }
    const RowS h = H.row(k);
    const double r = z[k] - z_pred[k] - h.dot(dx);
    // P h^T over the nonzero entries of h (pose, accelerometer bias, this strut's backlash and
    // compliance, the time offset); P * h^T went through Eigen's GEMV dispatch.
    VecS PHt = VecS::Zero();
    for (int j = 0; j < kStates; ++j) {
      if (h[j] != 0.0) PHt += P_.col(j) * h[j];
    }
    const double S = h.dot(PHt) + variance[k];
    if (!(S > 0.0) || !std::isfinite(S)) continue;
    const double d2 = r * r / S;
    (*nis)[k] = d2;
    last_d2_ = std::max(last_d2_, d2);
    // the analysis: the reading's true sensitivity to c_k is the whole flex (the controller
    // compensates the sag at the nominal compliance: a compliance error leaves c_k sag_k in the
    // reading at rest too), to the CoM the load's d_flex_d_cg; its white noise the caller's
    // analysis_variance
    RowA h_true;
    double R_true = variance[k];
    VecA PHt_true;
    double S_true = S;
    if (options_.consider_analysis) {
      h_true.setZero();
      h_true.head<kStates>() = h;
      h_true.segment<3>(kAnalysisCg) = load.d_flex_d_cg.row(k);
      h_true.segment<3>(kAnalysisInertia) = load.d_flex_d_inertia.row(k);
      h_true[kAnalysisDamping + k] = load.d_flex_d_damping[k];
      if (quantisation) h_true[kAnalysisQuantisation + k] = 1.0;
      h_true[kCompliance + k] = load.flex[k];
      if (analysis_variance != nullptr) R_true = (*analysis_variance)[k];
      S_true = analysisInnovationVariance(h_true, R_true, &PHt_true);
    }
    if (analysis_nis != nullptr) (*analysis_nis)[k] = r * r / S_true;
    if (!(d2 <= options_.strut_gate_chi2)) continue;
    VecS K = PHt / S;
    if (any_consider) {
      // Schmidt update: K = [K_x; 0], P - K (P h^T)^T - (P h^T) K^T + K S K^T. Column j
      // outside the consider set (K_j = PHt_j / S) loses PHt K_j, column j inside it
      // (K_j = 0) loses K PHt_j: P_cc stays, each cross covariance is corrected once, at the
      // cost of the ordinary rank-one update.
      for (int j = 0; j < kStates; ++j) {
        if (consider[j]) K[j] = 0.0;
      }
      dx += K * r;
      for (int j = 0; j < kStates; ++j) {
        if (consider[j]) {
          P_.col(j) -= K * PHt[j];
        } else {
          P_.col(j) -= PHt * K[j];
        }
      }
    } else {
      dx += K * r;
      for (int j = 0; j < kStates; ++j) P_.col(j) -= K * PHt[j];  // rank one, column by column
    }
    if (options_.consider_analysis) josephUpdate(K, PHt_true, S_true);
    ++used;
  }
  P_ = 0.5 * (P_ + P_.transpose());
  if (options_.consider_analysis) mirrorAnalysis();
  if (used > 0 && dx.allFinite()) x_ = retract(x_, dx);
  if (quantisation) {
    // the readings the posterior predicts (to first order): the next cycle's change from these
    // is the motion the filter predicts, not its own correction
    const StrutLengths z_post = (used > 0 && dx.allFinite()) ? StrutLengths(z_pred + H * dx) : z_pred;
    have_z_pred_ = z_post.allFinite();
    if (have_z_pred_) last_z_pred_ = z_post;
  }
  return used;
}

void StrutEkf::reseedBacklash(int k, double value, double sigma) noexcept {
  const int i = kBacklash + k;
  x_.backlash[k] = value;
  P_.row(i).setZero();
  P_.col(i).setZero();
  P_(i, i) = sigma * sigma;
  if (options_.consider_analysis) {
    P_true_.row(i).setZero();
    P_true_.col(i).setZero();
    P_true_(i, i) = sigma * sigma;
  }
}

void StrutEkf::shiftBacklash(int k, double delta) noexcept { x_.backlash[k] += delta; }

void StrutEkf::clampBacklash(const StrutLengths& bound) noexcept {
  x_.backlash = x_.backlash.cwiseMax(-bound).cwiseMin(bound);
}

void StrutEkf::reseedPose(const Pose& T_b_i, double t, const imu::ImuSample& sample, double rotation_sigma,
                          double position_sigma, double velocity_sigma, const Vec3& v_b_i) noexcept {
  x_.nav.R_b_i = T_b_i.R;
  x_.nav.p_b_i = T_b_i.p;
  x_.nav.v_b_i = v_b_i;
  x_.nav.t = t;
  last_sample_ = sample;
  const double sigmas[3] = {rotation_sigma, velocity_sigma, position_sigma};
  for (int b = 0; b < 3; ++b) {
    for (int k = 0; k < 3; ++k) {
      const int i = 3 * b + k;
      P_.row(i).setZero();
      P_.col(i).setZero();
      P_(i, i) = sigmas[b] * sigmas[b];
      if (options_.consider_analysis) {
        P_true_.row(i).setZero();
        P_true_.col(i).setZero();
        P_true_(i, i) = sigmas[b] * sigmas[b];
      }
    }
  }
}

void StrutEkf::reseedPose(const Pose& T_b_i, double t, const imu::ImuSample& sample, double rotation_sigma,
                          double position_sigma, double velocity_sigma) noexcept {
  const Vec3 at_rest = Vec3::Zero();
  reseedPose(T_b_i, t, sample, rotation_sigma, position_sigma, velocity_sigma, at_rest);
}

}  // namespace hexapose::fusion
