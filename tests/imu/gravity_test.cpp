#include "hexapose/imu/gravity.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

using hexapose::imu::gravityInBase;
using hexapose::imu::Mat3;
using hexapose::imu::normalGravity;
using hexapose::imu::Vec3;

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(Gravity, Wgs84NormalGravityAtEquatorAndPole) {
  // WGS84 defining values: gamma_e = 9.7803253359, gamma_p = 9.8321849378 m/s^2.
  EXPECT_NEAR(normalGravity(0.0, 0.0), 9.7803253359, 1e-9);
  EXPECT_NEAR(normalGravity(90.0 * kDeg, 0.0), 9.8321849378, 1e-9);
  // Free-air gradient about -3.086e-6 /s^2 per metre.
  const double dg = normalGravity(52.94 * kDeg, 1000.0) - normalGravity(52.94 * kDeg, 0.0);
  EXPECT_NEAR(dg, -3.086e-3, 2e-5);
}

TEST(Gravity, LevelBasePointsDown) {
  const Vec3 g_b = gravityInBase(52.94 * kDeg, 50.0);
  EXPECT_DOUBLE_EQ(g_b.x(), 0.0);
  EXPECT_DOUBLE_EQ(g_b.y(), 0.0);
  EXPECT_NEAR(g_b.z(), -normalGravity(52.94 * kDeg, 50.0), 1e-15);
  EXPECT_NEAR(g_b.z(), -9.8127, 1e-3);  // Nottingham, about 9.813 m/s^2
}

TEST(Gravity, TiltedBaseAndGivenMagnitude) {
  // Base tilted by 2 deg about its x axis relative to level: gravity gains a y component.
  const Mat3 R_level_b = Eigen::AngleAxisd(2.0 * kDeg, Vec3::UnitX()).toRotationMatrix();
  const Vec3 g_b = gravityInBase(0.0, 0.0, R_level_b, 9.81);
  EXPECT_NEAR(g_b.norm(), 9.81, 1e-12);
  EXPECT_NEAR(g_b.y(), -9.81 * std::sin(2.0 * kDeg), 1e-12);
  EXPECT_NEAR(g_b.z(), -9.81 * std::cos(2.0 * kDeg), 1e-12);
  EXPECT_NEAR((R_level_b * g_b - Vec3(0, 0, -9.81)).norm(), 0.0, 1e-12);
}
