#include "hexapose/fusion/machine_model.hpp"

#include <Eigen/LU>
#include <cmath>

namespace hexapose::fusion {
namespace {

bool fail(std::string* why, const char* key, const char* what) {
  if (why != nullptr) *why = std::string(key) + ": " + what;
  return false;
}

template <typename M>
bool finiteNonNegative(const M& m) {
  return m.allFinite() && (m.array() >= 0.0).all();
}

/// Solves J^T x = w; false when J^T is (numerically) singular.
bool solveTransposed(const Mat66& J, const Vec6& w, Vec6* x) noexcept {
  const Eigen::PartialPivLU<Mat66> lu(J.transpose());
  const double rcond = lu.rcond();
  if (!(rcond > 1e-12)) {
    x->setZero();
    return false;
  }
  *x = lu.solve(w);
  return x->allFinite();
}

/// The flex per unit of three load directions: m/k J^-T w for the wrench columns w per unit
/// (the accelerometer's, the CoM's, the inertia's and the tool force's Jacobians alike); zero
/// and false when J^T is singular.
bool flexJacobian(const StrutFlexModel& model, const Mat66& J, const Eigen::Matrix<double, 6, 3>& w,
                  Eigen::Matrix<double, 6, 3>* d_flex) noexcept {
  const Eigen::PartialPivLU<Mat66> lu(J.transpose());
  if (!(lu.rcond() > 1e-12)) {
    d_flex->setZero();
    return false;
  }
  *d_flex = model.mass_over_stiffness.asDiagonal() * lu.solve(w);
  return d_flex->allFinite();
}

}  // namespace

bool MachineModel::isValid(std::string* why) const {
  if (!finiteNonNegative(flex.mass_over_stiffness)) return fail(why, "mass_over_stiffness", "must be finite and >= 0");
  if (!finiteNonNegative(flex.inertia_over_mass)) return fail(why, "inertia_over_mass", "must be finite and >= 0");
  if (!flex.p_p_cg.allFinite()) return fail(why, "p_p_cg", "must be finite");
  if (!finiteNonNegative(flex.damping_time)) return fail(why, "strut_damping", "must be finite and >= 0");
  if (!finiteNonNegative(backlash)) return fail(why, "backlash", "must be finite and >= 0");
  if (!imu.accel_bias.allFinite() || !imu.accel_scale_misalignment.allFinite() || !imu.gyro_bias.allFinite() ||
      !imu.gyro_scale_misalignment.allFinite() || !imu.mount_rotation.allFinite() || !imu.lever_arm.allFinite()) {
    return fail(why, "imu", "calibration values must be finite");
  }
  if (!(std::abs(imu.time_offset) < 0.1)) return fail(why, "time_offset", "must be finite and within +-0.1 s");
  if (!(sag.mass >= 0.0) || !(sag.stiffness >= 0.0)) return fail(why, "sag_feed_forward", "mass and stiffness >= 0");
  if (!(encoder_resolution >= 0.0) || !std::isfinite(encoder_resolution))
    return fail(why, "encoder_resolution", "must be finite and >= 0");
  const MachineModelSigma& s = sigma;
  if (!finiteNonNegative(s.mass_over_stiffness) || !finiteNonNegative(s.inertia_over_mass) ||
      !finiteNonNegative(s.p_p_cg) || !finiteNonNegative(s.damping_time) || !finiteNonNegative(s.backlash) ||
      !finiteNonNegative(s.accel_bias) || !finiteNonNegative(s.accel_scale_misalignment) ||
      !finiteNonNegative(s.gyro_bias) || !finiteNonNegative(s.gyro_scale_misalignment) ||
      !finiteNonNegative(s.mount_rotation) || !finiteNonNegative(s.lever_arm) || !(s.time_offset >= 0.0) ||
      !std::isfinite(s.time_offset)) {
    return fail(why, "sigma", "every 1-sigma must be finite and >= 0");
  }
  return true;
}

MachineModel nominalMachineModel(double platform_mass, const Vec3& platform_inertia, double strut_stiffness,
                                 double strut_damping, double encoder_backlash, const Vec3& p_p_i_nominal) {
  MachineModel m;
  const double mk = platform_mass / strut_stiffness;
  m.flex.mass_over_stiffness.setConstant(mk);
  m.flex.inertia_over_mass = platform_inertia / platform_mass;
  m.flex.p_p_cg.setZero();
  m.flex.damping_time.setConstant(strut_damping / strut_stiffness);
  m.backlash.setConstant(encoder_backlash);
  m.imu.lever_arm = p_p_i_nominal;
  m.sag = {platform_mass, strut_stiffness};
  m.sigma.mass_over_stiffness.setConstant(0.3 * mk);
  m.sigma.inertia_over_mass = 0.3 * m.flex.inertia_over_mass;
  m.sigma.p_p_cg.setConstant(0.02);
  m.sigma.damping_time = m.flex.damping_time;
  m.sigma.backlash.setConstant(encoder_backlash);
  m.sigma.mount_rotation.setConstant(5e-3);
  m.sigma.lever_arm.setConstant(5e-3);
  m.sigma.time_offset = 1e-3;
  return m;
}

PlatformLoad platformLoadFromImu(const Vec3& f_p_imu, const Vec3& w_p, const Vec3& dw_p, const Vec3& p_p_imu,
                                 const Vec3& p_p_cg) noexcept {
  const Vec3 r = p_p_cg - p_p_imu;
  PlatformLoad load;
  load.f_p_cg = f_p_imu + dw_p.cross(r) + w_p.cross(w_p.cross(r));
  load.w_p = w_p;
  load.dw_p = dw_p;
  return load;
}

bool strutFlex(const StrutFlexModel& model, const Mat66& J, const PlatformLoad& load, StrutLengths* flex) noexcept {
  const Vec3 G = model.inertia_over_mass;
  Vec6 w_over_m;
  w_over_m << load.f_p_cg,
      model.p_p_cg.cross(load.f_p_cg) + G.cwiseProduct(load.dw_p) + load.w_p.cross(G.cwiseProduct(load.w_p));
  Vec6 f_over_m;
  const bool ok = solveTransposed(J, w_over_m, &f_over_m);
  *flex = model.mass_over_stiffness.cwiseProduct(f_over_m);
  return ok;
}

bool strutFlexAccelJacobian(const StrutFlexModel& model, const Mat66& J, const Mat3& R_p_imu,
                            Eigen::Matrix<double, 6, 3>* d_flex_d_f_imu) noexcept {
  Eigen::Matrix<double, 6, 3> w;
  w.topRows<3>() = R_p_imu;
  w.bottomRows<3>() = hat(model.p_p_cg) * R_p_imu;
  return flexJacobian(model, J, w, d_flex_d_f_imu);
}

bool strutFlexToolForceJacobian(const StrutFlexModel& model, const Mat66& J, const Mat3& R_b_p, const Vec3& p_p_tcp,
                                double mass, Eigen::Matrix<double, 6, 3>* d_flex_d_force) noexcept {
  if (!(mass > 0.0) || !std::isfinite(mass)) {
    d_flex_d_force->setZero();
    return false;
  }
  Eigen::Matrix<double, 6, 3> w;  // the wrench about p's origin, in p, per newton in b, over the mass
  w.topRows<3>() = R_b_p.transpose() / mass;
  w.bottomRows<3>() = hat(p_p_tcp) * R_b_p.transpose() / mass;
  return flexJacobian(model, J, w, d_flex_d_force);
}

bool strutFlexCgJacobian(const StrutFlexModel& model, const Mat66& J, const PlatformLoad& load,
                         Eigen::Matrix<double, 6, 3>* d_flex_d_cg) noexcept {
  const Mat3 A = hat(load.dw_p) + hat(load.w_p) * hat(load.w_p);
  Eigen::Matrix<double, 6, 3> w;
  w.topRows<3>() = A;
  w.bottomRows<3>() = -hat(load.f_p_cg) + hat(model.p_p_cg) * A;
  return flexJacobian(model, J, w, d_flex_d_cg);
}

bool strutFlexInertiaJacobian(const StrutFlexModel& model, const Mat66& J, const PlatformLoad& load,
                              Eigen::Matrix<double, 6, 3>* d_flex_d_inertia) noexcept {
  Eigen::Matrix<double, 6, 3> w;
  w.topRows<3>().setZero();
  w.bottomRows<3>() = Mat3(load.dw_p.asDiagonal()) + hat(load.w_p) * load.w_p.asDiagonal();
  return flexJacobian(model, J, w, d_flex_d_inertia);
}

bool sagFeedForward(const SagFeedForward& sag, const Pose& T_b_p, const Mat66& J, const Vec3& g_b,
                    StrutLengths* sag_lengths) noexcept {
  if (!sag.enabled()) {
    sag_lengths->setZero();
    return true;
  }
  Vec6 wrench;
  wrench << -sag.mass * (T_b_p.R.transpose() * g_b), Vec3::Zero();
  Vec6 F;
  const bool ok = solveTransposed(J, wrench, &F);
  *sag_lengths = F / sag.stiffness;
  return ok;
}

}  // namespace hexapose::fusion
