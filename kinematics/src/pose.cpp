#include "hexapose/kinematics/pose.hpp"

#include <cmath>

namespace hexapose {

Mat3 rotationFromRpy(const Vec3& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

Vec3 rpyFromRotation(const Mat3& R) {
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  return {roll, pitch, yaw};
}

Pose Pose::fromQuaternion(const Eigen::Quaterniond& q, const Vec3& p) { return {q.normalized().toRotationMatrix(), p}; }

Pose Pose::fromRpy(const Vec3& rpy, const Vec3& p) { return {rotationFromRpy(rpy), p}; }

Eigen::Quaterniond Pose::quaternion() const {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

Pose retract(const Pose& T, const Vec6& xi) noexcept { return {T.R * expSO3(xi.tail<3>()), T.p + T.R * xi.head<3>()}; }

Vec6 poseError(const Pose& T_ref, const Pose& T) noexcept {
  Vec6 xi;
  xi.head<3>() = T_ref.R.transpose() * (T.p - T_ref.p);
  xi.tail<3>() = logSO3(T_ref.R.transpose() * T.R);
  return xi;
}

}  // namespace hexapose
