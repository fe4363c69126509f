#include "hexapose/imu/allan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

using namespace hexapose::imu;

TEST(Allan, WhiteNoiseFallsAsOneOverRootTau) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  const double fs = 100.0, N = 2e-3;
  AllanAccumulator acc;
  for (int k = 0; k < 300000; ++k) acc.push(5.0 + N * std::sqrt(fs) * n(rng));  // offset is invisible
  const auto points = acc.compute(1.0 / fs);
  ASSERT_GT(points.size(), 30u);
  EXPECT_EQ(points.front().cluster_size, 1);
  EXPECT_LE(points.back().cluster_size, 300000 / 9);
  for (const auto& p : points) {
    if (p.cluster_size > 3000) break;
    EXPECT_NEAR(p.deviation / (N / std::sqrt(p.tau)), 1.0, 5.0 * p.relative_error + 0.01) << "tau " << p.tau;
  }
}

TEST(Allan, FitRecoversExactTermsFromAnExactCurve) {
  const double N = 1e-3, B = 5e-5, K = 2e-6;
  std::vector<AllanPoint> points;
  for (double tau = 0.01; tau < 1e5; tau *= 1.3) {
    AllanPoint p;
    p.tau = tau;
    p.deviation = std::sqrt(N * N / tau + 2.0 * std::numbers::ln2 / std::numbers::pi * B * B + K * K * tau / 3.0);
    p.relative_error = 0.01;
    points.push_back(p);
  }
  const AllanFit fit = fitAllan(points);
  ASSERT_EQ(fit.status, AllanFitStatus::Ok);
  EXPECT_NEAR(fit.white_density, N, 1e-9);
  EXPECT_NEAR(fit.bias_instability, B, 1e-9);
  EXPECT_NEAR(fit.random_walk, K, 1e-12);
  EXPECT_LT(fit.rms_relative_residual, 1e-9);
}

TEST(Allan, FitKeepsTermsNonNegativeAndReportsTooFewPoints) {
  const double N = 1e-3;
  std::vector<AllanPoint> points;
  for (double tau = 0.01; tau < 100; tau *= 2.0) points.push_back({tau, N / std::sqrt(tau), 1, 0.01});
  const AllanFit fit = fitAllan(points);
  ASSERT_EQ(fit.status, AllanFitStatus::Ok);
  EXPECT_NEAR(fit.white_density, N, 1e-12);
  EXPECT_GE(fit.bias_instability, 0.0);
  EXPECT_GE(fit.random_walk, 0.0);
  EXPECT_LT(fit.random_walk, 1e-9);
  points.resize(2);
  EXPECT_EQ(fitAllan(points).status, AllanFitStatus::TooFewPoints);
}

TEST(Allan, StreamingEqualsWholeRecordAcrossBlocks) {
  // More than one storage block (2^20 samples) so the blocked inner loop is exercised.
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> x(1200000);
  double walk = 0.0;
  for (auto& v : x) {
    walk += 1e-3 * n(rng);
    v = n(rng) + walk;
  }
  const auto a = allanDeviation(x, 0.01, 5);
  // Reference: the plain definition, for a few cluster sizes.
  for (const auto& p : a) {
    if (p.cluster_size != 1 && p.cluster_size != 100 && p.cluster_size != 10000) continue;
    const size_t m = static_cast<size_t>(p.cluster_size);
    std::vector<double> theta(x.size() + 1, 0.0);
    for (size_t i = 0; i < x.size(); ++i) theta[i + 1] = theta[i] + (x[i] - x[0]);
    double acc = 0.0;
    for (size_t k = 0; k + 2 * m <= x.size(); ++k) {
      const double d = theta[k + 2 * m] - 2 * theta[k + m] + theta[k];
      acc += d * d;
    }
    const double ref = std::sqrt(acc / (2.0 * m * m * (x.size() + 1 - 2 * m)));
    EXPECT_NEAR(p.deviation / ref, 1.0, 1e-9) << "m = " << m;
  }
}
