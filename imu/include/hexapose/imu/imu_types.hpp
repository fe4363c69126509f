#pragma once
/// Value types of the imu module (SI units; frames per conventions.md). The imu module does
/// not know the kinematics module: rigid-body quantities come in as plain Eigen values, of the
/// types the Lie-group core declares once (hexapose/lie/types.hpp, target hexapose::lie).
#include <Eigen/Core>

#include "hexapose/lie/types.hpp"

namespace hexapose::imu {

using hexapose::Mat3;
using hexapose::Vec3;

/// One six-axis sample: specific force f_i = R_b_i^T (a_b - g_b) [m/s^2] and angular rate
/// w_i [rad/s], both in the IMU frame i, instantaneous values at time t [s].
struct ImuSample {
  double t = 0.0;
  Vec3 f_i = Vec3::Zero();
  Vec3 w_i = Vec3::Zero();
};

/// Rigid motion of the platform frame p at one instant, as a simulator or an analytic
/// trajectory knows it.
struct RigidMotion {
  Mat3 R_b_p = Mat3::Identity();  ///< attitude of p in b
  Vec3 a_b_p = Vec3::Zero();      ///< acceleration of the origin of p, in b [m/s^2]
  Vec3 w_p = Vec3::Zero();        ///< angular rate of p relative to b, in p [rad/s]
  Vec3 dw_p = Vec3::Zero();       ///< angular acceleration, in p [rad/s^2]
};

/// Where the IMU sits on the platform: T_p_i (rotation R_p_i, lever arm p_p_i [m]).
struct ImuMount {
  Mat3 R_p_i = Mat3::Identity();
  Vec3 p_p_i = Vec3::Zero();
};

/// The exact six-axis reading of an ideal IMU at `mount` on a platform in `motion`, with
/// gravity g_b [m/s^2] (gravity.hpp): the lever-arm acceleration
///   a_b_i = a_b_p + R_b_p (dw_p x p_p_i + w_p x (w_p x p_p_i)),
/// then f_i = R_b_i^T (a_b_i - g_b), w_i = R_p_i^T w_p (conventions.md "IMU samples").
inline ImuSample exactImuSample(double t, const RigidMotion& motion, const ImuMount& mount, const Vec3& g_b) {
  const Vec3& r = mount.p_p_i;
  const Vec3 a_b_i = motion.a_b_p + motion.R_b_p * (motion.dw_p.cross(r) + motion.w_p.cross(motion.w_p.cross(r)));
  const Mat3 R_b_i = motion.R_b_p * mount.R_p_i;
  ImuSample s;
  s.t = t;
  s.f_i = R_b_i.transpose() * (a_b_i - g_b);
  s.w_i = mount.R_p_i.transpose() * motion.w_p;
  return s;
}

}  // namespace hexapose::imu
