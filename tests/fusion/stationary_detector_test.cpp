// The IMU stationarity test of the static dwell (issue 8): chi-square variance test over a
// fixed window, with hysteresis.
#include "hexapose/fusion/stationary_detector.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace hexapose {
namespace {

// The industrial MEMS IMU of config/sensors at 1 kHz: white noise per sample [m/s^2], [rad/s].
constexpr double kSigmaF = 60e-6 * 9.80665 * 31.6227766;
constexpr double kSigmaW = 0.15 * std::numbers::pi / 180.0 / 60.0 * 31.6227766;

struct Record {
  std::mt19937_64 rng{42};
  std::normal_distribution<double> n{0.0, 1.0};
  double ringing = 0.0;  ///< 40 Hz specific-force amplitude on x [m/s^2]
  /// Sample k at 1 kHz, normalised by the sigmas: gravity and biases (constant) plus noise.
  void sample(int k, Vec3* f, Vec3* w) {
    const Vec3 f_true =
        Vec3(0.02, -0.015, 9.81) + Vec3::UnitX() * ringing * std::sin(2 * std::numbers::pi * 40 * k * 1e-3);
    const Vec3 w_true(8.7e-4, -5.2e-4, 3.5e-4);  // the gyro's residual bias (0.05 deg/s)
    *f = (f_true + kSigmaF * Vec3(n(rng), n(rng), n(rng))) / kSigmaF;
    *w = (w_true + kSigmaW * Vec3(n(rng), n(rng), n(rng))) / kSigmaW;
  }
};

TEST(StationaryDetector, ChiSquareQuantileIsWilsonHilferty) {
  EXPECT_NEAR(fusion::chiSquareQuantile(100.0, 2.3263479), 135.807, 0.1);       // 0.99 quantile
  EXPECT_NEAR(fusion::chiSquareQuantile(594.0, 0.0), 594.0 - 2.0 / 3.0, 0.05);  // the median
}

TEST(StationaryDetector, FiresOnAStillRecordOnceTheWindowIsFull) {
  fusion::StationaryDetector d(100, 3.0, 5.0);
  Record r;
  Vec3 f, w;
  int still = 0;
  for (int k = 0; k < 5000; ++k) {
    r.sample(k, &f, &w);
    const bool s = d.push(f, w);
    if (k < 99) {
      EXPECT_FALSE(s) << k;  // not before the window is full
    }
    still += s ? 1 : 0;
  }
  // the hysteresis keeps it: at z 5 a still window is taken for motion with probability 3e-7
  EXPECT_GE(still, 5000 - 99);
  EXPECT_LT(d.statistic(), d.exitThreshold());
}

TEST(StationaryDetector, DoesNotFireOnA40HzRingingOfSmallAmplitude) {
  // 0.05 m/s^2 at 40 Hz is 0.8 um of motion, 2.7 sigma of the accelerometer's noise per
  // sample: the ringing 0.1 s after a move on the machine-tool plant (hexapod-100mm truth)
  fusion::StationaryDetector d(100, 3.0, 5.0);
  Record r;
  r.ringing = 0.05;
  Vec3 f, w;
  for (int k = 0; k < 5000; ++k) {
    r.sample(k, &f, &w);
    EXPECT_FALSE(d.push(f, w)) << k;
  }
  EXPECT_GT(d.statistic(), d.enterThreshold());
}

TEST(StationaryDetector, AStillnessAssumedAtAResetIsTestedOnThePartialWindow) {
  fusion::StationaryDetector d(100, 3.0, 5.0);
  Record r;
  Vec3 f, w;
  d.reset(true);  // at rest by precondition: still at once
  r.sample(0, &f, &w);
  EXPECT_TRUE(d.push(f, w));
  // a ringing starting at once is caught before the window is full
  r.ringing = 0.2;
  int first_moving = -1;
  for (int k = 1; k < 100 && first_moving < 0; ++k) {
    r.sample(k, &f, &w);
    if (!d.push(f, w)) first_moving = k;
  }
  EXPECT_GT(first_moving, 0);
  EXPECT_LT(first_moving, 100);
  // a non-finite sample empties the window
  EXPECT_FALSE(d.push(Vec3::Constant(NAN), w));
  EXPECT_EQ(d.count(), 0);
  EXPECT_FALSE(d.still());
}

}  // namespace
}  // namespace hexapose
