// The simulator's truth a commissioning is scored against (commission/simulated.hpp): the
// IMU biases are the ones the record carried, its in-run instability included.
#include <gtest/gtest.h>

#include <string>

#include "hexapose/commission/simulated.hpp"

using namespace hexapose;

namespace {

/// A short record (0.5 s rest, a 0.4 s move) of an IMU whose only errors are constant biases and
/// fast Gauss-Markov biases (0.2 s: their mean over the record is far from 0), the accelerometer
/// with a random walk too; no noise, no band limit, no converter, no scale or mount, so that a
/// measured sample is the exact one plus its bias terms and the test can take them back out.
sim::HexapodScenario biasedImuScenario() {
  sim::HexapodScenario s;
  s.rest_before = 0.5;
  sim::TcpMove move;
  move.position = (s.geometry.T_b_p_home * Pose{Mat3::Identity(), s.geometry.p_p_tcp}).p + Vec3(0.005, 0.0, 0.0);
  move.profile.a_max = 1.0;
  s.moves.push_back(move);
  const Vec3 b_a(2e-2, -1.5e-2, 1e-2), b_g(1e-3, -6e-4, 4e-4);
  for (int k = 0; k < 3; ++k) {
    imu::AxisErrors& a = s.imu.accelerometer.axis[k];
    a.bias = b_a[k];
    a.bias_instability = 5e-3;
    a.correlation_time = 0.2;
    a.random_walk = 1e-3;
    imu::AxisErrors& g = s.imu.gyroscope.axis[k];
    g.bias = b_g[k];
    g.bias_instability = 5e-4;
    g.correlation_time = 0.2;
  }
  return s;
}

}  // namespace

// What the fit's constant bias estimates is the bias during the record: the truth's gyro and
// accel biases are the deterministic ones plus the record-mean of the random bias states over
// the IMU samples the fit uses (every imu_decimation-th), to rounding, and not the
// deterministic ones alone (trueMachineModel(scenario, t_on), the former truth).
TEST(SimulatedTruth, BiasIsTheRecordMeanOfTheSensorsBias) {
  const sim::HexapodScenario s = biasedImuScenario();
  std::string why;
  ASSERT_TRUE(s.isValid(&why)) << why;
  const uint64_t seed = 11;
  commission::CommissioningSetup u;
  ASSERT_TRUE(commission::simulateCommissioning(s, seed, false, &u, &why)) << why;
  ASSERT_TRUE(u.truth.has_value());
  const sim::HexapodRunResult run = sim::runHexapod(s, seed, 0);  // the same record again
  ASSERT_TRUE(run.summary.ok()) << run.summary.message;
  ASSERT_EQ(run.imu.size(), u.record.imu.size());
  const size_t d = static_cast<size_t>(u.options.imu_decimation);
  ASSERT_GE(d, 1u);

  // The random terms from the record: measured - exact - constant bias, averaged as the fit
  // samples the IMU.
  const fusion::MachineModel deterministic = commission::trueMachineModel(s, run.time_since_power_on);
  Vec3 random_a = Vec3::Zero(), random_g = Vec3::Zero();
  size_t count = 0;
  for (size_t i = 0; i < run.imu.size(); i += d, ++count) {
    random_a += run.imu[i].f_i - run.imu_exact[i].f_i - deterministic.imu.accel_bias;
    random_g += run.imu[i].w_i - run.imu_exact[i].w_i - deterministic.imu.gyro_bias;
  }
  random_a /= static_cast<double>(count);
  random_g /= static_cast<double>(count);
  const Vec3 expected_a = deterministic.imu.accel_bias + random_a;
  const Vec3 expected_g = deterministic.imu.gyro_bias + random_g;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(u.truth->imu.gyro_bias[k], expected_g[k], 1e-14) << "gyro axis " << k;
    EXPECT_NEAR(u.truth->imu.accel_bias[k], expected_a[k], 1e-13) << "accel axis " << k;
    // the in-run part is far from nothing on this record (5e-4 rad/s, 5e-3 m/s^2 instabilities)
    EXPECT_GT(std::abs(u.truth->imu.gyro_bias[k] - deterministic.imu.gyro_bias[k]), 1e-6) << "gyro axis " << k;
    EXPECT_GT(std::abs(u.truth->imu.accel_bias[k] - deterministic.imu.accel_bias[k]), 1e-5) << "accel axis " << k;
  }
  // The sensor's own bias states (HexapodRunResult::imu_bias) are what the record carried.
  const commission::RecordBias all = commission::recordMeanBias(run, 1);
  Vec3 random_g_all = Vec3::Zero();
  for (size_t i = 0; i < run.imu.size(); ++i) random_g_all += run.imu[i].w_i - run.imu_exact[i].w_i;
  random_g_all /= static_cast<double>(run.imu.size());
  EXPECT_LT((all.gyro - random_g_all).cwiseAbs().maxCoeff(), 1e-14);
  // Everything else in the truth is the deterministic model's.
  EXPECT_EQ(u.truth->imu.mount_rotation, deterministic.imu.mount_rotation);
  EXPECT_EQ(u.truth->imu.gyro_scale_misalignment, deterministic.imu.gyro_scale_misalignment);
  EXPECT_EQ(u.truth->flex.mass_over_stiffness, deterministic.flex.mass_over_stiffness);
}
