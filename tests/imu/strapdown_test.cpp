#include "hexapose/imu/strapdown.hpp"

#include <gtest/gtest.h>

#include "analytic_trajectory.hpp"

namespace hexapose {
namespace {

const Vec3 kGravity(0.0, 0.0, -9.81);

imu::ImuSample sampleAt(const test::AnalyticTrajectory& traj, const imu::ImuMount& mount, double t) {
  return imu::exactImuSample(t, traj.motion(t), mount, kGravity);
}

// Integrates the analytic trajectory and returns the final position error of the IMU.
double finalPositionError(double rate_hz, double duration) {
  test::AnalyticTrajectory traj;
  traj.T0 = Pose{Mat3::Identity(), Vec3(0, 0, 0.8)};
  imu::ImuMount mount;
  mount.p_p_i = Vec3(0.05, 0.02, 0.03);
  mount.R_p_i = rotationFromRpy(Vec3(0.1, -0.2, 0.5));
  const Pose T_p_i{mount.R_p_i, mount.p_p_i};
  imu::NavState x;
  const Pose T0 = traj.pose(0.0) * T_p_i;
  x.R_b_i = T0.R;
  x.p_b_i = T0.p;
  x.v_b_i = traj.velocityOfPoint(0.0, mount.p_p_i);
  const int n = static_cast<int>(duration * rate_hz);
  imu::ImuSample prev = sampleAt(traj, mount, 0.0);
  for (int k = 1; k <= n; ++k) {
    const imu::ImuSample s = sampleAt(traj, mount, k / rate_hz);
    imu::NavState next;
    EXPECT_EQ(imu::strapdownStep(x, prev, s, kGravity, &next), imu::StrapdownStatus::Ok);
    x = next;
    prev = s;
  }
  const Pose truth = traj.pose(n / rate_hz) * T_p_i;
  EXPECT_LT(logSO3(truth.R.transpose() * x.R_b_i).norm(), 1e-5);
  return (x.p_b_i - truth.p).norm();
}

TEST(Strapdown, ConstantAccelerationAndRateAreExact) {
  imu::NavState x;
  x.R_b_i = rotationFromRpy(Vec3(0.2, 0.1, -0.3));
  x.v_b_i = Vec3(0.1, 0.0, -0.2);
  const Vec3 w(0.3, -0.2, 0.5);    // constant body rate
  const Vec3 a_b(0.5, -1.0, 2.0);  // constant acceleration, but f_i varies as the body turns
  const imu::NavState x0 = x;
  imu::ImuSample prev{0.0, x.R_b_i.transpose() * (a_b - kGravity), w};
  const double dt = 1e-3;
  for (int k = 1; k <= 1000; ++k) {
    const double t = k * dt;
    const Mat3 R_t = x0.R_b_i * expSO3(w * t);
    const imu::ImuSample s{t, R_t.transpose() * (a_b - kGravity), w};
    imu::NavState next;
    ASSERT_EQ(imu::strapdownStep(x, prev, s, kGravity, &next), imu::StrapdownStatus::Ok);
    x = next;
    prev = s;
  }
  // Attitude is exact; f varies non-linearly while the body turns, so a stays within O(dt^2).
  EXPECT_LT((x.R_b_i - x0.R_b_i * expSO3(w * 1.0)).norm(), 1e-12);
  EXPECT_LT((x.v_b_i - (x0.v_b_i + a_b)).norm(), 1e-6);
  EXPECT_LT((x.p_b_i - (x0.v_b_i + 0.5 * a_b)).norm(), 1e-6);
}

TEST(Strapdown, StaticIsExact) {
  imu::NavState x;
  x.R_b_i = rotationFromRpy(Vec3(0.2, 0.1, -0.3));
  x.p_b_i = Vec3(0.1, 0.2, 0.8);
  const imu::ImuSample s0{0.0, x.R_b_i.transpose() * -kGravity, Vec3::Zero()};
  imu::NavState cur = x;
  for (int k = 1; k <= 5000; ++k) {
    imu::ImuSample s1 = s0;
    s1.t = k * 1e-3;
    imu::ImuSample s0k = s0;
    s0k.t = (k - 1) * 1e-3;
    ASSERT_EQ(imu::strapdownStep(cur, s0k, s1, kGravity, &cur), imu::StrapdownStatus::Ok);
  }
  EXPECT_LT((cur.p_b_i - x.p_b_i).norm(), 1e-12);
  EXPECT_LT(cur.v_b_i.norm(), 1e-12);
}

TEST(Strapdown, ConvergesAtSecondOrderOnACurvedTrajectory) {
  const double e1 = finalPositionError(250.0, 1.0);
  const double e2 = finalPositionError(500.0, 1.0);
  const double e4 = finalPositionError(1000.0, 1.0);
  EXPECT_LT(e4, 1e-5);
  // halving the step divides the error by about 4
  EXPECT_GT(e1 / e2, 3.2);
  EXPECT_LT(e1 / e2, 4.8);
  EXPECT_GT(e2 / e4, 3.2);
  EXPECT_LT(e2 / e4, 4.8);
}

TEST(Strapdown, BadInputGivesStatusAndLeavesOutputAlone) {
  imu::NavState x, out;
  out.t = 42.0;
  imu::ImuSample s0{0.0, Vec3(0, 0, 9.81), Vec3::Zero()};
  imu::ImuSample s1 = s0;
  s1.t = 0.0;
  EXPECT_EQ(imu::strapdownStep(x, s0, s1, kGravity, &out), imu::StrapdownStatus::BadTimeStep);
  s1.t = 1e-3;
  s1.f_i.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(imu::strapdownStep(x, s0, s1, kGravity, &out), imu::StrapdownStatus::NonFinite);
  EXPECT_EQ(out.t, 42.0);
}

}  // namespace
}  // namespace hexapose
