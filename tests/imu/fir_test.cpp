#include "hexapose/imu/fir.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <vector>

namespace hexapose::imu {
namespace {

// |H(f)| evaluated independently of firAmplitude: the DTFT of the taps.
double dtftMagnitude(const FirFilter& f, double hz) {
  std::complex<double> s = 0.0;
  for (size_t k = 0; k < f.taps.size(); ++k)
    s += f.taps[k] * std::exp(std::complex<double>(0.0, -2.0 * M_PI * hz / f.sample_rate_hz * k));
  return std::abs(s);
}

FirFilter design(double cutoff, double transition, double attenuation) {
  FirDesignOptions o;
  o.sample_rate_hz = 1000.0;
  o.cutoff_hz = cutoff;
  o.transition_hz = transition;
  o.stopband_attenuation_db = attenuation;
  FirFilter f;
  const FirDesignSummary s = designLowPassFir(o, &f);
  EXPECT_TRUE(s.ok()) << s.message;
  return f;
}

TEST(Fir, MeetsPassbandRippleAndStopbandAttenuation) {
  for (double A : {40.0, 60.0, 80.0}) {
    const FirFilter f = design(100.0, 40.0, A);
    ASSERT_EQ(f.taps.size() % 2, 1u);
    const double delta = std::pow(10.0, -A / 20.0);
    double ripple = 0.0, stop = 0.0;
    for (int i = 0; i <= 4000; ++i) {
      ripple = std::max(ripple, std::abs(dtftMagnitude(f, 80.0 * i / 4000.0) - 1.0));
      stop = std::max(stop, dtftMagnitude(f, 120.0 + 380.0 * i / 4000.0));
    }
    EXPECT_LE(ripple, delta * 1.001) << "A = " << A;
    EXPECT_LE(20.0 * std::log10(stop), -A + 0.01) << "A = " << A;
    // The 160 Hz and 270 Hz vibration of the paper's test bed is in the stopband.
    EXPECT_LE(dtftMagnitude(f, 160.0), delta * 1.001);
    EXPECT_LE(dtftMagnitude(f, 270.0), delta * 1.001);
  }
}

TEST(Fir, ZeroPhaseKeepsTheMotionBandAndConstantsAtTheEdges) {
  const FirFilter f = design(100.0, 40.0, 60.0);
  const int n = 2000;
  std::vector<double> x(n), y(n);
  for (int k = 0; k < n; ++k)
    x[k] = 0.3 + 0.01 * k / 1000.0 + std::sin(2 * M_PI * 40.0 * k / 1000.0) +
           0.5 * std::sin(2 * M_PI * 270.0 * k / 1000.0);
  ASSERT_TRUE(applyZeroPhase(f, x, y).ok());
  const size_t m = f.delaySamples();
  for (size_t k = m; k + m < n; ++k) {
    const double want = 0.3 + 0.01 * k / 1000.0 + std::sin(2 * M_PI * 40.0 * k / 1000.0);
    EXPECT_NEAR(y[k], want, 2e-3) << k;
  }
  // A constant plus a ramp (a rest level with drift) passes unchanged everywhere, edges included.
  std::vector<double> ramp(n), out(n);
  for (int k = 0; k < n; ++k) ramp[k] = 2.0 - 0.5 * k / 1000.0;
  ASSERT_TRUE(applyZeroPhase(f, ramp, out).ok());
  for (int k = 0; k < n; ++k) EXPECT_NEAR(out[k], ramp[k], 1e-12) << k;
}

TEST(Fir, CausalOutputLagsByTheKnownDelay) {
  const FirFilter f = design(100.0, 40.0, 60.0);
  const int n = 1500;
  std::vector<double> x(n), y(n);
  for (int k = 0; k < n; ++k) x[k] = std::sin(2 * M_PI * 25.0 * k / 1000.0) + std::sin(2 * M_PI * 160.0 * k / 1000.0);
  ASSERT_TRUE(applyCausal(f, x, y).ok());
  const size_t d = f.delaySamples();
  EXPECT_DOUBLE_EQ(f.delaySeconds(), d / 1000.0);
  for (size_t k = 2 * d; k < n; ++k) EXPECT_NEAR(y[k], std::sin(2 * M_PI * 25.0 * (k - double(d)) / 1000.0), 2e-3);
  // The streaming form gives the same samples (it starts from rest at x[0]).
  CausalFir stream(f);
  for (int k = 0; k < n; ++k) EXPECT_NEAR(stream.step(x[k]), y[k], 1e-12);
}

TEST(Fir, BadOptionsAndInputsGiveAStatus) {
  FirDesignOptions o;
  o.cutoff_hz = 490.0;  // stopband beyond Nyquist
  FirFilter f;
  FirDesignSummary s = designLowPassFir(o, &f);
  EXPECT_EQ(s.status, SeriesStatus::InvalidOptions);
  EXPECT_FALSE(s.message.empty());
  o = {};
  o.transition_hz = 0.01;
  o.max_taps = 101;
  EXPECT_EQ(designLowPassFir(o, &f).status, SeriesStatus::InvalidOptions);
  const FirFilter good = design(100.0, 40.0, 60.0);
  std::vector<double> x = {1, 2, std::numeric_limits<double>::quiet_NaN(), 4}, y(4), z(3);
  EXPECT_EQ(applyZeroPhase(good, x, y).status, SeriesStatus::NonFinite);
  EXPECT_EQ(applyZeroPhase(good, x, y).index, 2u);
  EXPECT_EQ(applyCausal(good, x, z).status, SeriesStatus::SizeMismatch);
  std::vector<double> one = {1.0}, o1(1);
  EXPECT_EQ(applyZeroPhase(good, one, o1).status, SeriesStatus::TooShort);
}

}  // namespace
}  // namespace hexapose::imu
