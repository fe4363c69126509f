#include "hexapose/imu/smoother.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "hexapose/imu/fir.hpp"
#include "hexapose/imu/reconstruct.hpp"
#include "move_fixture.hpp"

namespace hexapose::imu {
namespace {

using testing::minimumJerkMove;
using testing::rms;

std::vector<unsigned char> restMask(const testing::Move& m) {
  std::vector<unsigned char> rest(m.t.size());
  for (size_t k = 0; k < m.t.size(); ++k) rest[k] = (m.t[k] < m.t_start || m.t[k] > m.t_end) ? 1 : 0;
  return rest;
}

TEST(Smoother, WithoutAidingItIsTheTrapezoidIntegral) {
  const auto m = minimumJerkMove();
  const size_t n = m.t.size();
  std::vector<double> x(n), v(n), a(n), vt(n), xt(n);
  SmootherOptions o;
  o.initial_bias_sigma = 1e-12;  // b = 0 known: no correction can happen
  const SmootherSummary s = smoothMotion({m.t, m.a, {}, {}}, o, {x, v, a, {}});
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s.zupt_count, 0u);
  ASSERT_TRUE(integrateCumulative(IntegrationRule::Trapezoid, m.t, m.a, 0.0, vt).ok());
  ASSERT_TRUE(integrateCumulative(IntegrationRule::Trapezoid, m.t, vt, 0.0, xt).ok());
  // The state-space step x+ = x + h v + h^2/2 u differs from the double trapezoid only by
  // O(h^2) on the move; both converge to the truth.
  EXPECT_LT(rms(x, m.x), 1e-6);
  EXPECT_LT(rms(v, vt), 1e-9);
}

TEST(Smoother, RestPeriodsRemoveABiasAndBeatLinearReconstructionOnDrift) {
  const auto m = minimumJerkMove();
  const size_t n = m.t.size();
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 1e-4 * std::sqrt(1000.0));
  std::vector<double> a(n);
  // Bias 20 mg drifting by 1 mg/s: linear reconstruction removes only its mean over the window.
  for (size_t k = 0; k < n; ++k) a[k] = m.a[k] + 0.2 + 0.01 * m.t[k] + noise(rng);
  SmootherOptions o;
  o.accel_noise_density = 1e-4;
  o.bias_random_walk = 1e-2;
  o.initial_bias_sigma = 1.0;
  std::vector<double> x(n), v(n), as(n), sx(n);
  const auto rest = restMask(m);
  const SmootherSummary s = smoothMotion({m.t, a, rest, {}}, o, {x, v, as, sx});
  ASSERT_TRUE(s.ok());
  EXPECT_GT(s.zupt_count, 1000u);
  EXPECT_NEAR(s.bias_start, 0.2, 2e-3);
  EXPECT_NEAR(s.bias_end, 0.2 + 0.01 * m.t.back(), 2e-3);
  std::vector<double> vi(n), xi(n), vc(n), xc(n);
  ASSERT_TRUE(integrateCumulative(IntegrationRule::Trapezoid, m.t, a, 0.0, vi).ok());
  ASSERT_TRUE(integrateCumulative(IntegrationRule::Trapezoid, m.t, vi, 0.0, xi).ok());
  ASSERT_TRUE(reconstructLinear(m.t, vi, xi, 0, n - 1, vc, xc).ok());
  const double e_smooth = rms(x, m.x), e_linear = rms(xc, m.x);
  EXPECT_LT(e_smooth, 0.5 * e_linear) << e_smooth << " vs " << e_linear;
  // The reported sigma is of the right size (within a factor 3 of the actual error).
  double mean_sigma = 0.0;
  for (double s2 : sx) mean_sigma += s2 / n;
  EXPECT_LT(e_smooth, 3.0 * mean_sigma + 1e-6);
}

// High-band (above ~20 Hz) RMS of e: e - lowpass(e), low-pass centred at 20 Hz.
double highBandRms(const std::vector<double>& e) {
  FirDesignOptions o;
  o.cutoff_hz = 20.0;
  o.transition_hz = 10.0;
  o.stopband_attenuation_db = 60.0;
  FirFilter f;
  EXPECT_TRUE(designLowPassFir(o, &f).ok());
  std::vector<double> lp(e.size());
  EXPECT_TRUE(applyZeroPhase(f, e, lp).ok());
  double s = 0.0;
  const size_t m = f.delaySamples();
  for (size_t k = m; k + m < e.size(); ++k) s += (e[k] - lp[k]) * (e[k] - lp[k]);
  return std::sqrt(s / static_cast<double>(e.size() - 2 * m));
}

TEST(Smoother, EncoderAidedKeepsEncoderAccuracyAndTheFortyHertzMode) {
  // The carriage rings at 40 Hz (50 um) once the move starts; the encoder (10 um white noise)
  // does not see it, the accelerometer (1 % scale error, 20 mg bias, noise) does.
  const auto m = minimumJerkMove();
  const size_t n = m.t.size();
  const double A = 50e-6, w = 2 * M_PI * 40.0, D = 0.1;
  std::vector<double> x_true(n), a_true(n), a(n), enc(n);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> an(0.0, 1e-4 * std::sqrt(1000.0)), en(0.0, 10e-6);
  for (size_t k = 0; k < n; ++k) {
    const double t = m.t[k], g = m.x[k] / D, g1 = m.v[k] / D, g2 = m.a[k] / D;
    x_true[k] = m.x[k] + A * g * std::sin(w * t);
    a_true[k] = m.a[k] + A * (g2 * std::sin(w * t) + 2 * g1 * w * std::cos(w * t) - g * w * w * std::sin(w * t));
    a[k] = 1.01 * a_true[k] + 0.2 + an(rng);
    enc[k] = m.x[k] + en(rng);
  }
  SmootherOptions o;
  o.accel_noise_density = 1e-4;
  o.bias_random_walk = 1e-4;
  o.initial_bias_sigma = 1.0;
  o.initial_position_sigma = 1e-3;
  o.estimate_scale_factor = true;
  o.initial_scale_sigma = 0.05;
  o.encoder_sigma = 10e-6;
  std::vector<double> x(n), v(n), as(n);
  const SmootherSummary s = smoothMotion({m.t, a, {}, enc}, o, {x, v, as, {}});
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s.encoder_count, n);
  EXPECT_NEAR(s.scale_factor, 0.01, 2e-3);
  std::vector<double> e_fused(n), e_enc(n);
  for (size_t k = 0; k < n; ++k) {
    e_fused[k] = x[k] - x_true[k];
    e_enc[k] = enc[k] - x_true[k];
  }
  const std::vector<double> zero(n, 0.0);
  EXPECT_LT(rms(e_fused, zero), 1.5 * 10e-6);
  EXPECT_LT(highBandRms(e_fused), 0.1 * highBandRms(e_enc));
}

TEST(Smoother, BadInputsGiveAStatus) {
  std::vector<double> t = {0, 0.001, 0.001, 0.003}, a(4, 0.0), x(4), v(4), as(4);
  SmootherOptions o;
  EXPECT_EQ(smoothMotion({t, a, {}, {}}, o, {x, v, as, {}}).status, SeriesStatus::NonMonotonicTime);
  t[2] = 0.002;
  a[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(smoothMotion({t, a, {}, {}}, o, {x, v, as, {}}).status, SeriesStatus::NonFinite);
  a[1] = 0.0;
  std::vector<double> small(3);
  EXPECT_EQ(smoothMotion({t, a, {}, {}}, o, {small, v, as, {}}).status, SeriesStatus::SizeMismatch);
  o.zupt_sigma = 0.0;
  EXPECT_EQ(smoothMotion({t, a, {}, {}}, o, {x, v, as, {}}).status, SeriesStatus::InvalidOptions);
}

}  // namespace
}  // namespace hexapose::imu
