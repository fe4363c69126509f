// Pipeline bookkeeping: the error table's filter and JSON, the IMU group delay, bad input.
// The estimator on the simulated machine is tested in estimator_test.cpp.
#include "hexapose/fusion/pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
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
