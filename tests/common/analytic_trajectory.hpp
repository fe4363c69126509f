#pragma once
/// An analytic platform trajectory with closed-form derivatives (GTSAM Scenario pattern):
///   p_b_p(t) = p0 + A sin(2 pi f t)            (per axis)
///   R_b_p(t) = R0 Exp(u theta(t)),  theta(t) = theta0 sin(2 pi f t),  fixed unit axis u
/// so the body rate is w_p = u theta'(t) and the angular acceleration dw_p = u theta''(t).
#include <cmath>
#include <numbers>

#include "hexapose/imu/imu_types.hpp"
#include "hexapose/kinematics/pose.hpp"

namespace hexapose::test {

struct AnalyticTrajectory {
  Pose T0;
  Vec3 amplitude = Vec3(0.05, -0.03, 0.02);  ///< [m]
  Vec3 axis = Vec3(0.3, -0.5, 0.8).normalized();
  double theta0 = 0.1;     ///< [rad]
  double frequency = 1.0;  ///< [Hz]

  double omega() const { return 2.0 * std::numbers::pi * frequency; }
  Pose pose(double t) const {
    return Pose{T0.R * expSO3(axis * theta0 * std::sin(omega() * t)), T0.p + amplitude * std::sin(omega() * t)};
  }
  imu::RigidMotion motion(double t) const {
    const double w = omega();
    imu::RigidMotion m;
    m.R_b_p = pose(t).R;
    m.a_b_p = -w * w * amplitude * std::sin(w * t);
    m.w_p = axis * theta0 * w * std::cos(w * t);
    m.dw_p = -axis * theta0 * w * w * std::sin(w * t);
    return m;
  }
  Vec3 velocityOfPoint(double t, const Vec3& r_p) const {
    const double w = omega();
    const imu::RigidMotion m = motion(t);
    return amplitude * w * std::cos(w * t) + m.R_b_p * m.w_p.cross(r_p);
  }
};

}  // namespace hexapose::test
