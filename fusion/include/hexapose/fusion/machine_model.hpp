#pragma once
/// The one model of what the strut encoders and the platform IMU get wrong, shared by the
/// real-time estimator (PoseCorrector, issue 8), the commissioning identification
/// (hexapose commission, issue 9) and the closed-loop correction law (issue 10). A machine
/// file (machine.yaml, docs/formats.md) holds one MachineModel with its 1-sigma priors.
///
/// Encoder measurement of strut k (SI; frames per conventions.md):
///   z_k = l_k(T_b_p) + flex_k - sag_k + backlash_k + n_k
///   l_k      the true strut length, inverse kinematics of the true platform pose;
///   flex_k   the elastic shortening the encoder cannot see: the drive sits behind the
///            spring, so the encoder reads the motor side, l_m = l + F_k / k_k, with F_k
///            the axial force of strut k (> 0 pushes the platform away from the base);
///   sag_k    the controller's gravity-sag feed-forward, subtracted by the controller from
///            what it reports (a known function of the commanded pose, SagFeedForward);
///   backlash_k  the drive's play, an offset within [-b_k / 2, +b_k / 2] that jumps to the
///            other side when the strut's motion reverses;
///   n_k      the encoder's own noise, resolution / sqrt(12).
/// The strut forces carry the platform's inertia and weight. With J the right-perturbation
/// Jacobian (inverse.hpp, rows [u_k^T, (P_k x u_k)^T] in p), the CoM at p_p_cg, the
/// specific force at the CoM in p  f_cg = R_b_p^T (a_b_cg - g_b)  and the rate w_p and its
/// derivative dw_p in p, the wrench about the origin of p is
///   W = ( m f_cg , m p_p_cg x f_cg + I_cg dw_p + w_p x I_cg w_p ),   J^T F = W,
/// so F = J^-T W and flex_k = F_k / k_k - (c_k / k_k) d/dt(F_k / k_k) to first order in the
/// strut damping (the spring-damper shortens by F / k low-passed with time constant c / k;
/// `damping_time` is c / k). Dividing by the mass makes the parameters identifiable from
/// motion alone (mass and stiffness appear only as their ratio):
///   flex_k = mass_over_stiffness_k * [ J^-T ( f_cg , p_p_cg x f_cg + G dw_p + w_p x G w_p ) ]_k
/// with G = I_cg / m = diag(inertia_over_mass) in p [m^2]. Because the IMU measures specific
/// force (gravity included), the static weight and the inertia come from one term.
///
/// IMU errors (the sensor model of sensor_model.hpp, as the estimator parameterises it):
///   f_meas = (I + S_a) R_mount^T f_i + b_a + noise,   w_meas = (I + S_g) R_mount^T w_i + b_g + noise,
/// S_* diagonal = scale-factor errors, off-diagonal = misalignment (cross-axis), R_mount =
/// Exp(imu_mount_rotation) the rotation of the real IMU axes against the nominal mount
/// T_p_i of the geometry, imu_lever_arm the real p_p_i [m] (replaces the nominal one), and
/// time_offset [s] the IMU's clock lag, the sensor's documented band limit excluded: the
/// sample stamped t is that filter's output for the motion sampled at t - time_offset (and
/// the samples before). The estimator adds the filter's DC group delay from the sensor file
/// (CorrectorOptions::imu_delay); commissioning fits the filter itself (commission::BandLimitModel).
#include <string>

#include "hexapose/kinematics/pose.hpp"

namespace hexapose::fusion {

/// Strut compliance and the platform's inertia, divided so that motion alone identifies it.
struct StrutFlexModel {
  Vec6 mass_over_stiffness = Vec6::Zero();  ///< m / k_k per strut [s^2]; all 0 disables the flex model
  Vec3 inertia_over_mass = Vec3::Zero();    ///< principal inertia about the CoM in p over m [m^2]
  Vec3 p_p_cg = Vec3::Zero();               ///< centre of mass of the moving platform in p [m]
  Vec6 damping_time = Vec6::Zero();         ///< c_k / k_k per strut [s]
  bool enabled() const noexcept { return (mass_over_stiffness.array() > 0.0).any(); }
};

/// The controller's gravity-sag feed-forward: sag = J^-T (-m R_b_p^T g_b, 0) / k at the
/// commanded pose, with the controller's own nominal mass and one stiffness (what the
/// controller is configured with, not the truth). Both 0: no feed-forward.
struct SagFeedForward {
  double mass = 0.0;       ///< [kg]
  double stiffness = 0.0;  ///< [N/m]
  bool enabled() const noexcept { return mass > 0.0 && stiffness > 0.0; }
};

/// IMU intrinsics and mount, relative to the nominal sensor file and geometry.
struct ImuCalibration {
  Vec3 accel_bias = Vec3::Zero();                ///< [m/s^2]
  Mat3 accel_scale_misalignment = Mat3::Zero();  ///< S_a (diag: scale factor, off-diag: misalignment) [-]
  Vec3 gyro_bias = Vec3::Zero();                 ///< [rad/s]
  Mat3 gyro_scale_misalignment = Mat3::Zero();   ///< S_g [-]
  Vec3 mount_rotation = Vec3::Zero();            ///< rotation vector of the real axes against T_p_i [rad]
  Vec3 lever_arm = Vec3::Zero();                 ///< real p_p_i [m] (nominal: the geometry's)
  double time_offset = 0.0;                      ///< IMU clock lag behind the encoders, band limit excluded [s]
};

/// 1-sigma of each parameter (the prior where nothing better is known, the identification's
/// uncertainty in a machine file). Same layout and units as the values by construction: the
/// sigmas are held in the value structs themselves.
struct MachineModelSigma : StrutFlexModel, ImuCalibration {
  Vec6 backlash = Vec6::Zero();  ///< [m]
};

/// Everything the estimator, the commissioning and the correction law share.
struct MachineModel {
  StrutFlexModel flex;
  Vec6 backlash = Vec6::Zero();  ///< full play b_k of each strut's drive [m]
  ImuCalibration imu;
  SagFeedForward sag;
  /// The encoders' data-sheet resolution (one count) [m]; not identified, carried from the
  /// prior to the identified file. It sets the encoder noise, resolution / sqrt(12), of the
  /// estimator and the commissioning. 0: not stated (the caller's own default applies).
  double encoder_resolution = 0.0;
  MachineModelSigma sigma;
  std::string source = "nominal";  ///< "nominal" or the machine file it was read from
  /// Finite values, sigmas >= 0, mass_over_stiffness, inertia_over_mass, damping_time and
  /// backlash >= 0, |time_offset| < 0.1 s. On failure returns false and says which key.
  bool isValid(std::string* why) const;
};

/// What a user knows before commissioning: the drawing's platform mass [kg] and principal
/// inertia about the CoM [kg m^2], one nominal strut stiffness [N/m] and damping [N s/m],
/// the CoM at the platform origin, the encoder data sheet's backlash [m], the geometry's
/// IMU lever arm; with honest priors: 30 % on the compliance ratios and inertia, 20 mm on
/// the CoM, 100 % on damping and backlash, 5 mrad mount, 5 mm lever arm, 1 ms time offset.
/// The IMU biases and scale factors start at 0 with the sensor file's sigmas (set by the
/// caller from imu::ImuModel). The sag feed-forward is the controller's (mass, stiffness).
MachineModel nominalMachineModel(double platform_mass, const Vec3& platform_inertia, double strut_stiffness,
                                 double strut_damping, double encoder_backlash, const Vec3& p_p_i_nominal);

/// Inertial and gravity load of the platform at one instant, as the IMU sees it.
struct PlatformLoad {
  Vec3 f_p_cg = Vec3::Zero();  ///< specific force at the CoM, in p [m/s^2]
  Vec3 w_p = Vec3::Zero();     ///< angular rate in p [rad/s]
  Vec3 dw_p = Vec3::Zero();    ///< angular acceleration in p [rad/s^2]
};

/// The specific force at the CoM from the one at the IMU: f_cg = f_i_in_p + dw x (r_cg - r_i)
/// + w x (w x (r_cg - r_i)), with f_p_imu = R_p_i f_i (already calibrated), r_i the IMU lever
/// arm and r_cg the CoM, both in p.
PlatformLoad platformLoadFromImu(const Vec3& f_p_imu, const Vec3& w_p, const Vec3& dw_p, const Vec3& p_p_imu,
                                 const Vec3& p_p_cg) noexcept;

/// Static strut flex F_k / k_k [m] (the damping term is the caller's: it needs the flex's
/// rate) for the load, at the pose whose Jacobian J = d lengths / d xi (right perturbation)
/// is given. Returns false (and zero flex) when J^T is singular (reciprocal condition below
/// 1e-12), so a caller lowers its weight instead of using Inf. Allocation-free, noexcept.
bool strutFlex(const StrutFlexModel& model, const Mat66& J, const PlatformLoad& load, StrutLengths* flex) noexcept;

/// d flex / d F_b [m/N] of the static flex for a force F_b (in b) on the tool at p_p_tcp: a
/// process force (a cut), which the IMU does not see as the platform's inertia. mass_over_
/// stiffness_k / mass times row k of J^-T (I ; [p_p_tcp]x) R_b_p^T, with `mass` the moving
/// mass [kg] the ratios are over (the controller's configured one, MachineModel::sag.mass).
/// False (and zero) when J^T is singular or mass is not > 0. Allocation-free, noexcept.
bool strutFlexToolForceJacobian(const StrutFlexModel& model, const Mat66& J, const Mat3& R_b_p, const Vec3& p_p_tcp,
                                double mass, Eigen::Matrix<double, 6, 3>* d_flex_d_force) noexcept;

/// d flex / d f_imu [m per m/s^2] of the static flex (strutFlex) with respect to the IMU's
/// specific force in its own axes, f_p = R_p_imu f_imu: mass_over_stiffness_k times row k of
/// J^-T (I ; [p_p_cg]x) R_p_imu. The estimator's Jacobian for the accelerometer bias and its
/// noise. False (and zero) when J^T is singular. Allocation-free, noexcept.
bool strutFlexAccelJacobian(const StrutFlexModel& model, const Mat66& J, const Mat3& R_p_imu,
                            Eigen::Matrix<double, 6, 3>* d_flex_d_f_imu) noexcept;

/// d flex / d p_p_cg [m/m] of the static flex (strutFlex) at `load` with respect to the CoM:
/// the load's lever arm moves with it (d f_cg / d p_p_cg = [dw_p]x + [w_p]x [w_p]x) and so does
/// the moment arm of f_cg, J^-T ( A ; -[f_cg]x + [p_p_cg]x A ) times mass_over_stiffness.
/// Returns false (and zero) when J^T is singular.
bool strutFlexCgJacobian(const StrutFlexModel& model, const Mat66& J, const PlatformLoad& load,
                         Eigen::Matrix<double, 6, 3>* d_flex_d_cg) noexcept;

/// d flex / d inertia_over_mass [m/m^2] of the static flex (strutFlex) at `load` with respect to
/// the three principal G_j: the moment G dw_p + w_p x G w_p is linear in G, column j of it
/// e_j dw_j + w_j (w_p x e_j), so J^-T ( 0 ; diag(dw_p) + [w_p]x diag(w_p) ) times
/// mass_over_stiffness. Returns false (and zero) when J^T is singular.
bool strutFlexInertiaJacobian(const StrutFlexModel& model, const Mat66& J, const PlatformLoad& load,
                              Eigen::Matrix<double, 6, 3>* d_flex_d_inertia) noexcept;

/// The controller's sag feed-forward at the commanded pose T_b_p (its Jacobian J) for
/// gravity g_b [m/s^2]. Zero when sag is disabled; false when J is singular.
bool sagFeedForward(const SagFeedForward& sag, const Pose& T_b_p, const Mat66& J, const Vec3& g_b,
                    StrutLengths* sag_lengths) noexcept;

}  // namespace hexapose::fusion
