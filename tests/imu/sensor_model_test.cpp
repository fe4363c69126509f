// The sensor error models: all off is exact; each term does what its parameter says.
#include "hexapose/imu/sensor_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

#include "hexapose/imu/allan.hpp"
#include "hexapose/imu/gravity.hpp"

namespace {
using namespace hexapose::imu;
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kG = 9.80665;

Mat3 Rz(double a) { return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix(); }
Mat3 rpy(double r, double p, double y) {
  return (Eigen::AngleAxisd(y, Vec3::UnitZ()) * Eigen::AngleAxisd(p, Vec3::UnitY()) *
          Eigen::AngleAxisd(r, Vec3::UnitX()))
      .toRotationMatrix();
}

// Analytic platform motion (GTSAM Scenario style): p(t) = A sin(W t) e, R(t) = Rz(th(t)) R0 with
// th = c sin(2t). The IMU point's acceleration follows in closed form from
// d2/dt2 Rz(th) = th'' Rz(th) hat(z) - th'^2 Rz(th) diag(1,1,0), independent of the
// lever-arm formula in exactImuSample.
struct Analytic {
  double A = 0.04, W = 7.0, c = 0.3;
  Vec3 e = Vec3(1.0, -2.0, 0.5).normalized();
  Mat3 R0 = rpy(0.2, -0.1, 0.7);
  double th(double t) const { return c * std::sin(2 * t); }
  double thd(double t) const { return 2 * c * std::cos(2 * t); }
  double thdd(double t) const { return -4 * c * std::sin(2 * t); }
  RigidMotion motion(double t) const {
    RigidMotion m;
    m.R_b_p = Rz(th(t)) * R0;
    m.a_b_p = -A * W * W * std::sin(W * t) * e;
    m.w_p = R0.transpose() * Vec3::UnitZ() * thd(t);
    m.dw_p = R0.transpose() * Vec3::UnitZ() * thdd(t);
    return m;
  }
  Vec3 pointAcceleration(double t, const Vec3& r_p) const {
    const Vec3 r0 = R0 * r_p;
    const Mat3 P = Vec3(1, 1, 0).asDiagonal();
    const Mat3 hz = (Mat3() << 0, -1, 0, 1, 0, 0, 0, 0, 0).finished();
    return -A * W * W * std::sin(W * t) * e + (thdd(t) * Rz(th(t)) * hz - thd(t) * thd(t) * Rz(th(t)) * P) * r0;
  }
};

TEST(SensorModel, AllErrorsOffIsExactOnAnalyticTrajectory) {
  const Analytic s;
  ImuMount mount;
  mount.p_p_i = Vec3(0.12, -0.07, 0.02);                    // off the platform origin
  mount.R_p_i = rpy(3.0 * kDeg, -5.0 * kDeg, 30.0 * kDeg);  // rotated mount
  const Mat3 R_level_b = rpy(0.5 * kDeg, -0.3 * kDeg, 0.0);
  const Vec3 g_b = gravityInBase(52.94 * kDeg, 50.0, R_level_b);  // site gravity
  ImuModel model;                                                 // every term off
  ASSERT_TRUE(model.isValid(1000.0, nullptr));
  ImuSensor sensor(model, 1000.0, 42);
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * 1e-3;
    const RigidMotion m = s.motion(t);
    const ImuSample exact = exactImuSample(t, m, mount, g_b);
    const Mat3 R_b_i = m.R_b_p * mount.R_p_i;
    const Vec3 f_expected = R_b_i.transpose() * (s.pointAcceleration(t, mount.p_p_i) - g_b);
    const Vec3 w_expected = mount.R_p_i.transpose() * (m.R_b_p.transpose() * Vec3::UnitZ() * s.thd(t));
    const ImuSample measured = sensor.sample(exact);
    worst = std::max({worst, (measured.f_i - f_expected).norm(), (measured.w_i - w_expected).norm()});
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(SensorModel, AtRestLevelReadsPlusG) {
  ImuMount mount;
  const ImuSample s = exactImuSample(0.0, RigidMotion{}, mount, Vec3(0, 0, -9.81));
  EXPECT_NEAR((s.f_i - Vec3(0, 0, 9.81)).norm(), 0.0, 1e-15);
}

TEST(SensorModel, ScaleCrossAxisAndBiasAreExactlyApplied) {
  SensorModel m = idealSensor(3);
  m.scale_misalignment << 1e-3, 2e-3, -1e-3, 0.5e-3, -2e-3, 3e-3, 1e-4, 0, 4e-3;
  m.axis[0].bias = 0.01;
  m.axis[1].bias = -0.02;
  m.axis[2].bias = 0.03;
  Sensor sensor(m, 100.0, 1);
  const Vec3 x(1.0, -3.0, 9.81);
  const Vec3 y = sensor.sample(0.0, x);
  const Vec3 expected = (Mat3::Identity() + m.scale_misalignment) * x + Vec3(0.01, -0.02, 0.03);
  EXPECT_LT((y - expected).norm(), 1e-14);
}

TEST(SensorModel, MountingMisalignmentLeaksGravity) {
  SensorModel m = idealSensor(1);
  m.mount_rotation = Vec3(0.0, 0.5 * kDeg, 0.0);  // tilt about y: x axis dips
  Sensor sensor(m, 100.0, 1);
  const Vec3 f(0.0, 0.0, kG);  // level and at rest
  const double y = sensor.sample(0.0, f).x();
  // x_s = R^T f: the x axis of the tilted case sees -g sin(theta).
  EXPECT_NEAR(y, -kG * std::sin(0.5 * kDeg), 1e-14);
}

TEST(SensorModel, SwitchOnDriftFollowsEquation2) {
  // The paper's fit: C0 = 2.37575 V, C1 = 0.00978 V, T = 25418.26 s, read through a 1 V/g
  // output with 2.5 V at zero g: the drift is set in m/s^2 and the volts reproduce eq. (2).
  const double s = 1.0 / kG;  // V per m/s^2
  SensorModel m = idealSensor(1);
  m.axis[0].drift_c0 = (2.37575 - 2.5) / s;
  m.axis[0].drift_c1 = 0.00978 / s;
  m.axis[0].drift_time_constant = 25418.26;
  m.voltage.enabled = true;
  m.voltage.zero_output = 2.5;
  m.voltage.sensitivity = s;
  ASSERT_TRUE(m.isValid(1.0, nullptr));
  const double t_on = 600.0;
  Sensor sensor(m, 1.0, 7, t_on);
  for (int k = 0; k < 7200; ++k) {
    const double t = k;
    sensor.sample(t, Vec3::Zero());
    const double expected = 2.37575 + 0.00978 * std::exp(-(t + t_on) / 25418.26);
    ASSERT_NEAR(sensor.lastVolts(0), expected, 1e-12) << "t = " << t;
  }
}

TEST(SensorModel, DigitalQuantisationStepIsExact) {
  SensorModel m = idealSensor(3);
  m.quantisation = 1.0 / 4096.0;
  Sensor sensor(m, 100.0, 1);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 x(std::sin(0.01 * k), 0.3 * std::cos(0.02 * k), 1e-3 * k);
    const Vec3 y = sensor.sample(0.01 * k, x);
    for (int a = 0; a < 3; ++a) {
      const double steps = y[a] / m.quantisation;
      EXPECT_EQ(steps, std::round(steps));
      EXPECT_LE(std::abs(y[a] - x[a]), 0.5 * m.quantisation + 1e-15);
    }
  }
}

TEST(SensorModel, AdcQuantisationAndSaturationAreExact) {
  // 16-bit converter over 0..5 V: one code is 5 / 65536 V = 7.63e-5 V = 74.8 ug at 1 V/g.
  SensorModel m = idealSensor(1);
  m.range = 2.0 * kG;
  m.voltage = {true, 2.5, 1.0 / kG, 16, 0.0, 5.0};
  Sensor sensor(m, 1000.0, 1);
  const double lsb = 5.0 / 65536.0;
  for (int k = 0; k < 2000; ++k) {
    const double a = 0.013 * (k - 1000) * kG / 6.5;
    const double y = sensor.sample(k * 1e-3, Vec3(a, 0, 0)).x();
    const double v = sensor.lastVolts(0);
    EXPECT_EQ(v / lsb, std::round(v / lsb));
    if (std::abs(a) < 2.0 * kG) {
      EXPECT_LE(std::abs(y - a), 0.5 * lsb * kG + 1e-12);
    }
  }
  // Saturation: beyond the range the output is the range, quantised by the converter.
  Sensor sat(m, 1000.0, 1);
  const double y_hi = sat.sample(0.0, Vec3(5.0 * kG, 0, 0)).x();
  EXPECT_NEAR(y_hi, 2.0 * kG, 0.5 * lsb * kG);
  SensorModel digital = idealSensor(3);
  digital.range = 3.0;
  Sensor d(digital, 100.0, 1);
  const Vec3 y = d.sample(0.0, Vec3(10.0, -10.0, 2.5));
  EXPECT_EQ(y.x(), 3.0);
  EXPECT_EQ(y.y(), -3.0);
  EXPECT_EQ(y.z(), 2.5);
}

TEST(SensorModel, BandLimitIsMinus3dBAtCutOff) {
  SensorModel m = idealSensor(1);
  m.band_limit_hz = 50.0;
  const double fs = 2000.0;
  auto amplitude = [&](double f) {
    Sensor sensor(m, fs, 1);
    double peak = 0.0;
    for (int k = 0; k < 4000; ++k) {
      const double t = k / fs;
      const double y = sensor.sample(t, Vec3(std::sin(2 * std::numbers::pi * f * t), 0, 0)).x();
      if (k > 2000) peak = std::max(peak, std::abs(y));
    }
    return peak;
  };
  EXPECT_NEAR(amplitude(50.0), std::sqrt(0.5), 0.01);
  EXPECT_NEAR(amplitude(2.0), 1.0, 0.01);
  EXPECT_LT(amplitude(400.0), 0.03);
  // A constant passes unchanged from the first sample (the filter starts in steady state).
  Sensor sensor(m, fs, 1);
  EXPECT_NEAR(sensor.sample(0.0, Vec3(9.81, 0, 0)).x(), 9.81, 1e-12);
  EXPECT_NEAR(sensor.sample(1.0 / fs, Vec3(9.81, 0, 0)).x(), 9.81, 1e-12);
}

TEST(SensorModel, WhiteNoiseAndRandomWalkRecoveredByAllan) {
  // White noise alone: N = 100 ug/sqrt(Hz) at 100 Hz.
  {
    SensorModel m = idealSensor(1);
    m.axis[0].white_density = 100e-6 * kG;
    Sensor sensor(m, 100.0, 11);
    AllanAccumulator acc;
    for (int k = 0; k < 200000; ++k) acc.push(sensor.sample(k * 0.01, Vec3(0.3, 0, 0)).x());
    const auto points = acc.compute(0.01);
    const AllanFit fit = fitAllan(points);
    ASSERT_EQ(fit.status, AllanFitStatus::Ok);
    EXPECT_NEAR(fit.white_density / m.axis[0].white_density, 1.0, 0.10);
  }
  // Random walk dominating from tau ~ 0.2 s on: K = 1e-3 u/sqrt(s), N = 1e-4 u/sqrt(Hz).
  {
    SensorModel m = idealSensor(1);
    m.axis[0].white_density = 1e-4;
    m.axis[0].random_walk = 1e-3;
    Sensor sensor(m, 10.0, 12);
    AllanAccumulator acc;
    for (int k = 0; k < 400000; ++k) acc.push(sensor.sample(k * 0.1, Vec3::Zero()).x());
    const AllanFit fit = fitAllan(acc.compute(0.1));
    ASSERT_EQ(fit.status, AllanFitStatus::Ok);
    EXPECT_NEAR(fit.random_walk / 1e-3, 1.0, 0.10);
    EXPECT_NEAR(fit.white_density / 1e-4, 1.0, 0.10);
  }
}

TEST(SensorModel, GaussMarkovBiasHasConfiguredSigmaAndCorrelation) {
  SensorModel m = idealSensor(1);
  m.axis[0].bias_instability = 0.02;
  m.axis[0].correlation_time = 1.0;
  const double fs = 50.0;
  Sensor sensor(m, fs, 5);
  std::vector<double> y(200000);
  for (size_t k = 0; k < y.size(); ++k) y[k] = sensor.sample(k / fs, Vec3::Zero()).x();
  double s2 = 0.0, c = 0.0;
  const size_t lag = 50;  // one correlation time
  for (size_t k = 0; k < y.size(); ++k) s2 += y[k] * y[k];
  for (size_t k = 0; k + lag < y.size(); ++k) c += y[k] * y[k + lag];
  s2 /= y.size();
  c /= (y.size() - lag);
  EXPECT_NEAR(std::sqrt(s2), 0.02, 0.002);
  EXPECT_NEAR(c / s2, std::exp(-1.0), 0.05);
}

TEST(SensorModel, DeterministicPerSeed) {
  SensorModel m = idealSensor(3);
  for (auto& a : m.axis) {
    a.white_density = 1e-3;
    a.random_walk = 1e-4;
    a.bias_instability = 1e-3;
    a.correlation_time = 10.0;
  }
  Sensor a(m, 100.0, 3), b(m, 100.0, 3), c(m, 100.0, 4);
  bool differs = false;
  for (int k = 0; k < 100; ++k) {
    const Vec3 ya = a.sample(k * 0.01, Vec3::Zero());
    const Vec3 yb = b.sample(k * 0.01, Vec3::Zero());
    const Vec3 yc = c.sample(k * 0.01, Vec3::Zero());
    EXPECT_EQ(ya, yb);
    differs = differs || (ya != yc);
  }
  EXPECT_TRUE(differs);
}

TEST(SensorModel, IsValidRejectsBadParameters) {
  std::string why;
  SensorModel m = idealSensor(1);
  m.axis[0].white_density = -1.0;
  EXPECT_FALSE(m.isValid(100.0, &why));
  EXPECT_NE(why.find("density"), std::string::npos);
  m = idealSensor(1);
  m.band_limit_hz = 300.0;
  EXPECT_FALSE(m.isValid(500.0, &why));
  EXPECT_NE(why.find("twice the band limit"), std::string::npos);
  EXPECT_TRUE(m.isValid(1000.0, &why));
  m.axis[0].bias_instability = 1e-3;  // without a correlation time
  EXPECT_FALSE(m.isValid(1000.0, &why));
}

}  // namespace
