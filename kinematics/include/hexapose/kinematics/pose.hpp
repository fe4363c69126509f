#pragma once
/// Rigid poses and the rotation group, per docs/formats.md.
///
/// Pose error and small rotations use the right perturbation:
///   T = T_ref * Exp(xi),  xi = (rho, phi) in R^6, rotation vector phi [rad], rho [m].
/// Here Exp is the *decoupled* exponential of SO(3) x R^3:
///   R = R_ref * Exp_SO3(phi),  p = p_ref + R_ref * rho,
/// which agrees with the SE(3) exponential to first order (so all Jacobians at xi = 0
/// are the same) and keeps position and rotation errors separately readable. The same
/// right-perturbation convention as the Lie-group core (hexapose/lie/so3.hpp), which has the
/// true SE(3) exponential (hexapose/lie/se3.hpp).
#include <Eigen/Geometry>

#include "hexapose/kinematics/types.hpp"
#include "hexapose/lie/so3.hpp"

namespace hexapose {

/// hat, Exp and Log of SO(3) for double: thin forwards to the Lie-group core
/// (hexapose/lie/so3.hpp, which states the tangent convention and holds the Jacobians).
/// Skew-symmetric matrix: hat(a) * b == a.cross(b).
inline Mat3 hat(const Vec3& a) noexcept { return lie::hat<double>(a); }
/// Exp of SO(3): rotation vector phi [rad] to rotation matrix (Rodrigues), exact near 0.
inline Mat3 expSO3(const Vec3& phi) noexcept { return lie::expSO3<double>(phi); }
/// Log of SO(3): rotation matrix to rotation vector [rad], |phi| <= pi; accurate near 0 and pi.
inline Vec3 logSO3(const Mat3& R) noexcept { return lie::logSO3<double>(R); }
/// R = Rz(yaw) * Ry(pitch) * Rx(roll), angles [rad] (conventions.md `rpy_deg`, in rad).
Mat3 rotationFromRpy(const Vec3& rpy);
/// Inverse of rotationFromRpy, pitch in [-pi/2, pi/2].
Vec3 rpyFromRotation(const Mat3& R);

/// Rigid pose T_a_c: x_a = R * x_c + p. Rotation kept as a matrix (the hot paths use it).
struct Pose {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();

  static Pose identity() { return {}; }
  /// From a unit quaternion q_a_c (Hamilton) and a position [m]; q is normalised.
  static Pose fromQuaternion(const Eigen::Quaterniond& q, const Vec3& p);
  /// From roll, pitch, yaw [rad] (R = Rz*Ry*Rx) and a position [m].
  static Pose fromRpy(const Vec3& rpy, const Vec3& p);

  Eigen::Quaterniond quaternion() const;  ///< unit, with qw >= 0
  Vec3 act(const Vec3& x_c) const noexcept { return R * x_c + p; }
  Pose inverse() const noexcept { return {R.transpose(), -(R.transpose() * p)}; }
  Pose operator*(const Pose& T_c_d) const noexcept { return {R * T_c_d.R, R * T_c_d.p + p}; }
  bool allFinite() const noexcept { return R.allFinite() && p.allFinite(); }
};

/// T * Exp(xi), xi = (rho, phi): the right-perturbation retraction described above.
Pose retract(const Pose& T, const Vec6& xi) noexcept;
/// xi with T = T_ref * Exp(xi): (R_ref^T (p - p_ref), Log(R_ref^T R)).
Vec6 poseError(const Pose& T_ref, const Pose& T) noexcept;

}  // namespace hexapose
