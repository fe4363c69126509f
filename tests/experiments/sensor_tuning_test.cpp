// imu/sensor_tuning.hpp: the data sheet -> the reduction chain's noise model, lag and units.
// (Here beside the experiments that use it; it belongs with the imu tests.)
#include "hexapose/imu/sensor_tuning.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace hexapose;

namespace {

TEST(SensorTuning, GaussMarkovAddsToTheRandomWalkInQuadrature) {
  imu::AxisErrors e;
  e.random_walk = 3e-4;
  EXPECT_DOUBLE_EQ(imu::equivalentBiasRandomWalk(e), 3e-4);
  e.bias_instability = 2e-3;
  EXPECT_DOUBLE_EQ(imu::equivalentBiasRandomWalk(e), 3e-4);  // no correlation time: no walk
  e.correlation_time = 100.0;
  EXPECT_NEAR(imu::equivalentBiasRandomWalk(e), std::sqrt(9e-8 + 2.0 * 4e-6 / 100.0), 1e-18);
}

TEST(SensorTuning, VoltsToSiInvertsTheOutput) {
  imu::VoltageOutput v;
  v.enabled = true;
  v.zero_output = 2.5;
  v.sensitivity = 0.1;  // V/(m/s^2)
  EXPECT_DOUBLE_EQ(imu::voltsToSi(v, 2.5 + 0.1 * 3.0), 3.0);
  imu::BiasModel m{2.6, 0.02, 500.0, 7.0};
  const imu::BiasModel si = imu::biasModelToSi(m, v);
  EXPECT_NEAR(si.c0, 1.0, 1e-12);
  EXPECT_NEAR(si.c1, 0.2, 1e-12);
  EXPECT_EQ(si.time_constant, 500.0);
  EXPECT_EQ(si.t0, 7.0);
  // The model in volts, converted, equals the converted curve at every time.
  for (double t : {0.0, 100.0, 1e4}) EXPECT_NEAR(si.evaluate(t), imu::voltsToSi(v, m.evaluate(t)), 1e-12);
}

TEST(SensorTuning, ReduceOptionsTakeTheNoiseAndTheExactLag) {
  imu::SensorModel m = imu::idealSensor(1);
  m.axis[0].white_density = 2e-4;
  m.axis[0].random_walk = 1e-5;
  m.band_limit_hz = 300.0;
  imu::ReduceOptions o;
  o.filter = false;
  imu::tuneReduceFromSensor(m, 1000.0, &o);
  EXPECT_EQ(o.smoother.accel_noise_density, 2e-4);
  EXPECT_EQ(o.smoother.bias_random_walk, 1e-5);
  EXPECT_EQ(o.sensor_delay_s, imu::bandLimitGroupDelay(m, 1000.0));
  EXPECT_GT(o.sensor_delay_s, 0.0);
  EXPECT_FALSE(o.filter);  // untouched
  m.axis[0].white_density = 0.0;
  m.band_limit_hz = 0.0;
  imu::tuneReduceFromSensor(m, 1000.0, &o);
  EXPECT_EQ(o.smoother.accel_noise_density, 1e-7);  // floored
  EXPECT_EQ(o.sensor_delay_s, 0.0);
}

}  // namespace
