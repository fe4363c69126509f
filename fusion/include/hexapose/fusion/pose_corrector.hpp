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

struct CorrectorOptions {
  EkfOptions ekf;
  FkOptions fk;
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
  Pose T_b_p_predicted;  ///< strapdown prediction (the FK seed)
  Pose T_b_p_fk;         ///< FK of the measured lengths
  FkSummary fk;          ///< its summary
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
  Pose last_T_b_p_;
  bool initialised_ = false;
};

}  // namespace hexapose::fusion
