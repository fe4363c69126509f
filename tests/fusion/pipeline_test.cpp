// Pipeline bookkeeping: the error table's filter and JSON, the IMU group delay, bad input.
// The estimator on the simulated machine is tested in estimator_test.cpp.
#include "hexapose/fusion/pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "hexapose/fusion/zero_phase.hpp"

namespace hexapose {
namespace {

TEST(Pipeline, ZeroPhaseHighPassKeepsTheRingingAndDropsTheMove) {
  // 4th-order Butterworth at 20 Hz, forward and backward: a 2 Hz component is gone, a 100 Hz
  // one passes unchanged in amplitude and phase, a constant offset is removed.
  const double rate = 1000.0;
  std::vector<double> slow(3000), fast(3000), sum(3000);
  for (size_t k = 0; k < sum.size(); ++k) {
    const double t = static_cast<double>(k) / rate;
    slow[k] = 1e-3 * std::sin(2.0 * std::numbers::pi * 2.0 * t) + 5e-4;
    fast[k] = 1e-6 * std::sin(2.0 * std::numbers::pi * 100.0 * t);
    sum[k] = slow[k] + fast[k];
  }
  const std::vector<double> y = fusion::zeroPhaseHighPass(sum, rate, 20.0);
  ASSERT_EQ(y.size(), sum.size());
  double worst = 0.0;
  for (size_t k = 300; k + 300 < y.size(); ++k) worst = std::max(worst, std::abs(y[k] - fast[k]));
  EXPECT_LT(worst, 2e-8);  // 2 % of the 100 Hz amplitude, against a 1000x larger 2 Hz signal
  const std::vector<double> no_hp = fusion::zeroPhaseHighPass(slow, rate, 20.0);
  double largest = 0.0;
  for (size_t k = 300; k + 300 < no_hp.size(); ++k) largest = std::max(largest, std::abs(no_hp[k]));
  EXPECT_LT(largest, 1e-8);
  EXPECT_TRUE(fusion::zeroPhaseHighPass(std::vector<double>{}, rate, 20.0).empty());
}

TEST(Pipeline, ErrorTableJsonHasOneObjectPerRow) {
  fusion::ErrorRow a;
  a.id = "encoder_fk";
  a.position_rms = 1.5e-5;
  fusion::ErrorRow b;
  b.id = "fused";
  const std::string json = fusion::errorTableJson({a, b});
  EXPECT_NE(json.find("{\"row\": \"encoder_fk\", \"pos_rms_m\": 1.5e-05,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"row\": \"fused\""), std::string::npos);
  EXPECT_NE(json.find("\"rot_hp20_rms_rad\": null}"), std::string::npos);  // no rate given: NaN -> null
  EXPECT_EQ(std::count(json.begin(), json.end(), '{'), 2);
}

TEST(Pipeline, GroupDelayIsTheSensorModelsLag) {
  // A ramp through the sensor's band limit comes out late by exactly the DC group delay.
  const double rate = 1000.0;
  for (const double f_c : {50.0, 200.0, 400.0}) {
    imu::ImuModel model;
    model.accelerometer.band_limit_hz = f_c;
    imu::Sensor sensor(model.accelerometer, rate, 1);
    double lag = 0.0;
    for (int k = 0; k < 2000; ++k) {
      const double t = k / rate;
      const Vec3 y = sensor.sample(t, Vec3(t, 0.0, 0.0));
      lag = t - y.x();
    }
    EXPECT_NEAR(fusion::imuGroupDelay(model, rate), lag, 1e-9) << f_c;
  }
  imu::ImuModel ideal;
  EXPECT_EQ(fusion::imuGroupDelay(ideal, rate), 0.0);
  imu::ImuModel nyquist;
  nyquist.accelerometer.band_limit_hz = 500.0;
  EXPECT_NEAR(fusion::imuGroupDelay(nyquist, rate), 0.0, 1e-9);
  imu::ImuModel slow;
  slow.accelerometer.band_limit_hz = 5.0;  // f_c << rate: the analog sqrt(2) / (2 pi f_c)
  EXPECT_NEAR(fusion::imuGroupDelay(slow, rate), std::sqrt(2.0) / (2.0 * std::numbers::pi * 5.0), 4.5e-5);  // 0.1 %
}

TEST(Pipeline, BandLimitInverseUndoesTheBiquadBetterThanTheLead) {
  // A 40 Hz sinusoid through the MEMS file's band limit (200 Hz at 1 kHz), then compensated:
  // the 3-tap FIR leaves about 1.1 % of the amplitude (|H C - 1|), the first-order lead 6.1 %.
  const double rate = 1000.0, f = 40.0, w = 2.0 * std::numbers::pi * f;
  imu::ImuModel model;
  model.accelerometer.band_limit_hz = 200.0;
  imu::Sensor sensor(model.accelerometer, rate, 1);
  const std::array<double, 3> c = fusion::imuBandLimitInverse(model, rate);
  const double tau = fusion::imuGroupDelay(model, rate);
  double y1 = 0.0, y2 = 0.0, fir_max = 0.0, lead_max = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double t = k / rate, y = sensor.sample(t, Vec3(std::sin(w * t), 0.0, 0.0)).x();
    if (k >= 500) {  // the biquad's transient has died out
      fir_max = std::max(fir_max, std::abs(c[0] * y + c[1] * y1 + c[2] * y2 - std::sin(w * t)));
      lead_max = std::max(lead_max, std::abs(y + tau * rate * (y - y1) - std::sin(w * t)));
    }
    y2 = y1;
    y1 = y;
  }
  EXPECT_GT(lead_max, 0.05);
  EXPECT_LT(fir_max, 0.015);
  EXPECT_NEAR(c[0] + c[1] + c[2], 1.0, 1e-12);  // DC gain 1
  // without a band limit (or at Nyquist: no filter) the FIR is the identity
  const std::array<double, 3> identity{1.0, 0.0, 0.0};
  EXPECT_EQ(fusion::imuBandLimitInverse(imu::ImuModel{}, rate), identity);
  imu::ImuModel nyquist;
  nyquist.accelerometer.band_limit_hz = 500.0;
  EXPECT_EQ(fusion::imuBandLimitInverse(nyquist, rate), identity);
}

TEST(Pipeline, TooFewSamplesAreRefused) {
  const Geometry g = defaultMachineToolGeometry();
  const std::vector<imu::ImuSample> imu(1);
  const std::vector<StrutLengths> l(1);
  const std::vector<Pose> T(1);
  const fusion::PipelineResult r = fusion::runPipeline(g, {}, {imu, l, T});
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.message.find("at least 2"), std::string::npos);
}

}  // namespace
}  // namespace hexapose
