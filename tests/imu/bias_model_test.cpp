#include "hexapose/imu/bias_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace hexapose::imu {
namespace {

// The paper's zero-input record: 2 h at one sample per second, eq. (2) with its fitted values.
constexpr double kC0 = 2.37575, kC1 = 0.00978, kT = 25418.26;

void paperRecord(uint64_t seed, double sigma, std::vector<double>* t, std::vector<double>* y) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  t->resize(7201);
  y->resize(7201);
  for (int k = 0; k <= 7200; ++k) {
    (*t)[k] = k;
    (*y)[k] = kC0 + kC1 * std::exp(-k / kT) + n(rng);
  }
}

TEST(BiasModel, RecoversKnownParametersWithinItsOwnUncertainty) {
  // Over 20 noise realisations the normalised errors (fit - truth) / sigma should look like
  // N(0, 1): at most a few beyond 2 sigma and none beyond 4 sigma.
  int beyond2 = 0;
  double chi2 = 0.0;
  const int runs = 20;
  for (int run = 0; run < runs; ++run) {
    std::vector<double> t, y;
    paperRecord(5000 + run, 2e-5, &t, &y);
    const BiasFitSummary s = fitBiasModel(t, y);
    ASSERT_EQ(s.status, BiasFitStatus::Converged) << s.message;
    const double z[3] = {(s.model.c0 - kC0) / s.sigma_c0, (s.model.c1 - kC1) / s.sigma_c1,
                         (s.model.time_constant - kT) / s.sigma_time_constant};
    for (double zi : z) {
      EXPECT_LT(std::abs(zi), 4.0);
      if (std::abs(zi) > 2.0) ++beyond2;
      chi2 += zi * zi;
    }
    EXPECT_NEAR(s.residuals.rms, 2e-5, 2e-6);
    EXPECT_LT(std::abs(s.residuals.autocorr_lag1), 4.0 / std::sqrt(7201.0));
    EXPECT_LT(std::abs(s.residuals.autocorr_lag2), 4.0 / std::sqrt(7201.0));
    EXPECT_GT(s.iterations, 0);
  }
  EXPECT_LE(beyond2, 12);  // expected 0.046 * 60 = 2.7 (the three z of one run are strongly correlated)
  // The three z of one run move together (C0, C1, T are correlated), so chi2 / 60 has about
  // 20 degrees of freedom: [0.3, 2.0] holds it with > 99 % probability.
  EXPECT_GT(chi2 / (3 * runs), 0.3);
  EXPECT_LT(chi2 / (3 * runs), 2.0);
}

TEST(BiasModel, FindsStartingValuesForAFastDecay) {
  std::vector<double> t(600), y(600);
  for (int k = 0; k < 600; ++k) {
    t[k] = 100.0 + 0.5 * k;  // the model keeps the record's clock: origin t0 = 100 s
    y[k] = -0.02 + 0.5 * std::exp(-(t[k] - 100.0) / 30.0);
  }
  const BiasFitSummary s = fitBiasModel(t, y);
  ASSERT_EQ(s.status, BiasFitStatus::Converged) << s.message;
  EXPECT_NEAR(s.model.c0, -0.02, 1e-8);
  EXPECT_NEAR(s.model.c1, 0.5, 1e-8);
  EXPECT_NEAR(s.model.time_constant, 30.0, 1e-6);
  EXPECT_DOUBLE_EQ(s.model.t0, 100.0);
  EXPECT_NEAR(s.model.evaluate(130.0), -0.02 + 0.5 * std::exp(-1.0), 1e-9);
  EXPECT_GT(s.initial_model.time_constant, 0.0);
}

TEST(BiasModel, ConstantRecordIsDegenerateNotSilent) {
  std::vector<double> t(100), y(100, 1.5);
  for (int k = 0; k < 100; ++k) t[k] = k;
  const BiasFitSummary s = fitBiasModel(t, y);
  // No drift at all: C1 = 0 leaves T undetermined, which the fit must say rather than
  // report an uncertainty it does not have.
  EXPECT_EQ(s.status, BiasFitStatus::Degenerate) << toString(s.status);
  EXPECT_TRUE(std::isinf(s.sigma_c1));
  EXPECT_TRUE(std::isinf(s.sigma_time_constant));
  EXPECT_NEAR(s.model.evaluate(50.0), 1.5, 1e-9);
}

TEST(BiasModel, ResidualStatisticsSeeCorrelation) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> e(20000);
  double s = 0.0;
  for (double& v : e) v = s = 0.8 * s + n(rng);  // AR(1): rho(1) = 0.8, rho(2) = 0.64
  const ResidualStats r = residualStatistics(e);
  EXPECT_EQ(r.count, e.size());
  EXPECT_NEAR(r.autocorr_lag1, 0.8, 0.02);
  EXPECT_NEAR(r.autocorr_lag2, 0.64, 0.03);
  EXPECT_NEAR(r.std_dev, 1.0 / std::sqrt(1 - 0.64), 0.05);
}

TEST(BiasModel, BadInputsGiveAStatus) {
  std::vector<double> t = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, y(10, 1.0);
  std::vector<double> t_dup = t;
  t_dup[4] = 3;
  EXPECT_EQ(fitBiasModel(t_dup, y).status, BiasFitStatus::NonMonotonicTime);
  EXPECT_EQ(fitBiasModel(t_dup, y).bad_index, 4u);
  std::vector<double> y_nan = y;
  y_nan[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(fitBiasModel(t, y_nan).status, BiasFitStatus::NonFinite);
  std::vector<double> t_short = {0, 1, 2}, y_short = {1, 1, 1};
  EXPECT_EQ(fitBiasModel(t_short, y_short).status, BiasFitStatus::TooShort);
  BiasFitOptions bad;
  bad.max_iterations = 0;
  EXPECT_EQ(fitBiasModel(t, y, bad).status, BiasFitStatus::InvalidOptions);
}

}  // namespace
}  // namespace hexapose::imu
