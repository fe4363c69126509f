#pragma once
/// The controller-facing API: once per control cycle (e.g. 1 kHz) it takes the IMU sample,
/// the six encoder lengths and the commanded pose, and returns the fused platform and TCP
/// pose, the pose error and the strut-length corrections (paper section 5, figures 11-12):
///   1. strapdown-propagate the EKF with the IMU sample -> predicted T_b_p (the FK seed);
///   2. Newton FK of the measured lengths from that seed (fallback: the previous pose);
///   3. fuse the FK pose into the EKF; its covariance is J^-1 diag(sigma_l^2) J^-T, the
///      strut-length uncertainty mapped through the FK Jacobian at the solution;
///   4. pose error xi with T_fused = T_commanded * Exp(xi) (right perturbation, pose.hpp);
///   5. strut corrections dl = IK(T_commanded * Exp(-xi)) - IK(T_commanded): the length
///      change that moves the platform back onto the commanded pose if the error persists.
/// step() allocates nothing, throws nothing and logs nothing.
#include <string>

#include "hexapose/fusion/ekf.hpp"
#include "hexapose/imu/imu_types.hpp"
#include "hexapose/kinematics/forward.hpp"

namespace hexapose::fusion {

/// Axial strut compliance, for correcting the encoder lengths by the elastic deflection the
/// encoders cannot see. The struts carry the platform's inertial load: with J the
/// right-perturbation Jacobian (inverse.hpp), the strut forces F solve
///   J^T F = (m R_b_p^T (a_b - g_b), I dw + w x I w)
/// and each strut shortens by F_k / k against its drive. The static part (gravity) is the
/// controller's sag feed-forward, already in the reported lengths, so the correction is
///   l_true = l_encoder - J^-T (m R_b_p^T a_b, 0) / k,
/// with a_b the platform acceleration from the IMU's specific force (bias-corrected by the
/// EKF). The torque term is left out: it needs the gyro differentiated, whose noise would
/// exceed the flex it explains; strut damping is left out too (a few % of critical).
struct StrutCompliance {
  double platform_mass = 0.0;    ///< moving mass carried by the struts [kg]; 0 disables
  double strut_stiffness = 0.0;  ///< axial stiffness of one strut [N/m]; 0 disables
  bool enabled() const { return platform_mass > 0.0 && strut_stiffness > 0.0; }
};

struct CorrectorOptions {
  EkfOptions ekf;
  FkOptions fk;
  StrutCompliance compliance;  ///< off by default
  /// Group delay of the IMU's own low-pass (band limit) [s]: each sample is advanced by a
  /// first-order lead, x + delay * dx/dt (dx/dt from the previous sample), so the strapdown
  /// and the compliance model see the motion of now, not of `delay` ago. A 2nd-order
  /// Butterworth at f_c delays by sqrt(2) / (2 pi f_c) (fusion::imuGroupDelay). 0 = off.
  double imu_delay = 0.0;
  /// 1-sigma uncertainty of each measured strut length as a measurement of the true strut
  /// [m]: encoder accuracy plus the strut compliance the encoder cannot see.
  double strut_length_sigma = 20e-6;
  /// Corrections larger than this [m] on any strut are not applied (status says so).
  double max_strut_correction = 2e-3;
  bool isValid(std::string* why) const;
};

enum class CorrectorStatus {
  Ok,
  ImuOnly,              ///< FK did not converge: the pose is the IMU prediction alone
  MeasurementRejected,  ///< FK pose failed the EKF gate: the pose is the IMU prediction
  CorrectionClamped,    ///< corrections exceeded max_strut_correction and are zeroed
  NonFinite,            ///< NaN/Inf in the inputs or the state; outputs are not valid
  NotInitialised,       ///< step() before reset()
};

const char* toString(CorrectorStatus status);

struct CorrectorOutput {
  double t = 0.0;
  Pose T_b_p_predicted;                            ///< strapdown prediction (the FK seed)
  Pose T_b_p_fk;                                   ///< FK of the measured lengths (compliance-corrected when enabled)
  StrutLengths strut_flex = StrutLengths::Zero();  ///< deflection subtracted from the encoders [m]
  FkSummary fk;                                    ///< its summary
  bool fk_used_fallback = false;
  Pose T_b_p_fused;                                       ///< fused platform pose
  Vec3 p_b_tcp = Vec3::Zero();                            ///< fused TCP position in b [m]
  Vec6 xi_error = Vec6::Zero();                           ///< T_fused = T_commanded * Exp(xi) (rho [m], phi [rad])
  StrutLengths strut_corrections = StrutLengths::Zero();  ///< add to the commanded lengths [m]
  EkfStatus ekf_update = EkfStatus::Ok;
};

class PoseCorrector {
 public:
  /// Keeps a copy of the geometry; g_b comes from its site (imu/gravity.hpp).
  PoseCorrector(const Geometry& geometry, const CorrectorOptions& options = {});

  /// Starts at rest: FK of `lengths` from `T_b_p_seed` gives the initial pose (returned
  /// status NonFinite/ImuOnly if that FK fails). `bias` is the prior IMU bias.
  CorrectorStatus reset(const imu::ImuSample& sample, const StrutLengths& lengths, const Pose& T_b_p_seed,
                        const imu::ImuBias& bias = {});

  /// One control cycle. Allocation-free, noexcept.
  CorrectorStatus step(const imu::ImuSample& sample, const StrutLengths& measured_lengths, const Pose& T_b_p_commanded,
                       CorrectorOutput* out) noexcept;

  const PoseEkf& ekf() const { return ekf_; }
  const Vec3& gravity() const { return g_b_; }

 private:
  Pose platformFromImu(const imu::NavState& x) const;

  Geometry geometry_;
  CorrectorOptions options_;
  Pose T_i_p_;  ///< inverse of the IMU mount
  Vec3 g_b_;
  PoseEkf ekf_;
  imu::ImuSample leadCompensated(const imu::ImuSample& sample) const;

  Pose last_T_b_p_;
  imu::ImuSample last_raw_;
  bool initialised_ = false;
};

}  // namespace hexapose::fusion
