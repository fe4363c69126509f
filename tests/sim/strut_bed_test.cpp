#include "hexapose/sim/strut_bed.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "spectrum.hpp"

using namespace hexapose;
using namespace hexapose::sim;

namespace {
StrutBedScenario bed() {
  StrutBedScenario s;
  s.profile = {ProfileShape::JerkLimited, 1.0, 0.4, 10.0, 250.0};
  s.zero_input_duration = 100.0;
  return s;
}
}  // namespace

TEST(StrutBed, IdealAccelerometerReadsTruthAndCarriageArrives) {
  const StrutBedScenario s = bed();
  ASSERT_TRUE(s.isValid(nullptr));
  const StrutRunResult r = runStrutTestBed(s, 1);
  ASSERT_TRUE(r.summary.ok()) << r.summary.message;
  ASSERT_EQ(r.t.size(), r.accel.size());
  double worst = 0.0;
  for (size_t i = 0; i < r.t.size(); ++i) worst = std::max(worst, std::abs(r.accel[i] - r.a[i]));
  EXPECT_LT(worst, 1e-9);
  EXPECT_NEAR(r.x.back(), 0.100, 5e-6);
  EXPECT_NEAR(r.x.front(), 0.0, 1e-15);
  // Truth is self-consistent: the trapezoid integral of a is v, of v is x.
  double v = 0.0, x = 0.0, worst_v = 0.0, worst_x = 0.0;
  for (size_t i = 1; i < r.t.size(); ++i) {
    const double dt = r.t[i] - r.t[i - 1];
    v += 0.5 * (r.a[i] + r.a[i - 1]) * dt;
    x += 0.5 * (r.v[i] + r.v[i - 1]) * dt;
    worst_v = std::max(worst_v, std::abs(v - r.v[i]));
    worst_x = std::max(worst_x, std::abs(x - r.x[i]));
  }
  EXPECT_LT(worst_v, 2e-4);
  EXPECT_LT(worst_x, 2e-6);
}

TEST(StrutBed, StrutRingsAtItsModeAndTheEncoderDoesNotSeeIt) {
  const StrutBedScenario s = bed();
  const StrutRunResult r = runStrutTestBed(s, 1);
  ASSERT_TRUE(r.summary.ok());
  // After the move: the laser shows the carriage ringing; the encoder sits still.
  const double t_end = s.rest_before + Profile(s.distance, s.profile).duration();
  std::vector<double> laser, enc;
  for (size_t i = 0; i < r.t.size(); ++i) {
    if (r.t[i] < t_end || r.t[i] > t_end + 0.5) continue;
    laser.push_back(r.x[i]);
    enc.push_back(r.encoder[i]);
  }
  const double f = dominantFrequency(laser, s.sample_rate_hz, 5.0, 200.0);
  EXPECT_NEAR(f, 40.0, 0.05 * 40.0);
  const auto [lo, hi] = std::minmax_element(laser.begin(), laser.end());
  EXPECT_GT(*hi - *lo, 10e-6);  // visible (tens of um) to the laser
  const auto [elo, ehi] = std::minmax_element(enc.begin(), enc.end());
  EXPECT_LE(*ehi - *elo, 2e-6);  // the motor side is servoed still: at most quantisation steps
}

TEST(StrutBed, AtRestStaysAtStart) {
  StrutBedScenario s = bed();
  s.distance = 0.0;
  s.start_position = 0.03;
  const StrutRunResult r = runStrutTestBed(s, 1);
  ASSERT_TRUE(r.summary.ok());
  for (size_t i = 0; i < r.t.size(); ++i) {
    ASSERT_NEAR(r.x[i], 0.03, 1e-12);
    ASSERT_NEAR(r.a[i], 0.0, 1e-9);
  }
}

TEST(StrutBed, DeterministicPerSeedAndRun) {
  StrutBedScenario s = bed();
  s.vibration = {{160.0, 0.5}, {270.0, 0.3}};
  s.accelerometer.axis[0].white_density = 8.1e-6 * 9.80665;
  const StrutRunResult a = runStrutTestBed(s, 7, 2), b = runStrutTestBed(s, 7, 2), c = runStrutTestBed(s, 7, 3);
  EXPECT_EQ(a.accel, b.accel);
  EXPECT_EQ(a.x, b.x);
  EXPECT_NE(a.accel, c.accel);
  EXPECT_DOUBLE_EQ(c.time_since_power_on - a.time_since_power_on, s.run_interval);
}

TEST(StrutBed, VibrationShowsInTheAccelerometerSpectrum) {
  StrutBedScenario s = bed();
  s.vibration = {{160.0, 2.0}};
  const StrutRunResult r = runStrutTestBed(s, 3);
  ASSERT_TRUE(r.summary.ok());
  std::vector<double> moving;
  const double t0 = s.rest_before, t1 = t0 + Profile(s.distance, s.profile).duration();
  for (size_t i = 0; i < r.t.size(); ++i)
    if (r.t[i] > t0 && r.t[i] < t1) moving.push_back(r.accel[i]);
  EXPECT_NEAR(dominantFrequency(moving, s.sample_rate_hz, 100.0, 400.0, 0.5), 160.0, 3.0);
}

TEST(StrutBed, MoveOutsideTheStrokeIsInvalid) {
  StrutBedScenario s = bed();
  s.distance = 0.5;
  std::string why;
  EXPECT_FALSE(s.isValid(&why));
  EXPECT_NE(why.find("stroke"), std::string::npos) << why;
}

TEST(StrutBed, ZeroInputFollowsTheSwitchOnDrift) {
  imu::SensorModel m = imu::idealSensor(1);
  m.axis[0].drift_c0 = -1.2;
  m.axis[0].drift_c1 = 0.1;
  m.axis[0].drift_time_constant = 25418.26;
  const ZeroInputRecord z = simulateZeroInput(m, imu::Vec3(0, 0, 9.81), 7200.0, 1.0, 1);
  ASSERT_EQ(z.t.size(), 7201u);
  for (size_t i = 0; i < z.t.size(); i += 100) {
    EXPECT_NEAR(z.value[i].x(), -1.2 + 0.1 * std::exp(-z.t[i] / 25418.26), 1e-12);
  }
}
