#include "hexapose/imu/integrate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace hexapose::imu {
namespace {

// Max error of the cumulative integral of cos over [0, 2] at every sample, for n steps.
// `warp` != 0 gives unequal, smoothly varying steps t = u + warp sin(pi u) / pi.
double maxError(IntegrationRule rule, int n, double warp) {
  std::vector<double> t(n + 1), f(n + 1), F(n + 1);
  for (int k = 0; k <= n; ++k) {
    const double u = 2.0 * k / n;
    t[k] = u + warp * std::sin(M_PI * u) / M_PI;
    f[k] = std::cos(3.0 * t[k]);
  }
  EXPECT_TRUE(integrateCumulative(rule, t, f, 1.0, F).ok());
  double err = 0.0;
  for (int k = 0; k <= n; ++k) err = std::max(err, std::abs(F[k] - (1.0 + std::sin(3.0 * t[k]) / 3.0)));
  return err;
}

double observedOrder(IntegrationRule rule, double warp) {
  return std::log2(maxError(rule, 200, warp) / maxError(rule, 400, warp));
}

TEST(Integrate, ConvergesAtTheoreticalOrdersEqualSteps) {
  EXPECT_NEAR(observedOrder(IntegrationRule::Rectangle, 0.0), 1.0, 0.1);
  EXPECT_NEAR(observedOrder(IntegrationRule::Trapezoid, 0.0), 2.0, 0.1);
  EXPECT_NEAR(observedOrder(IntegrationRule::Simpson, 0.0), 4.0, 0.25);
}

TEST(Integrate, ConvergesAtTheoreticalOrdersUnequalSteps) {
  EXPECT_NEAR(observedOrder(IntegrationRule::Rectangle, 0.3), 1.0, 0.1);
  EXPECT_NEAR(observedOrder(IntegrationRule::Trapezoid, 0.3), 2.0, 0.1);
  EXPECT_NEAR(observedOrder(IntegrationRule::Simpson, 0.3), 4.0, 0.3);
}

TEST(Integrate, ConstantStepOverloadMatchesTimeVector) {
  const int n = 101;
  std::vector<double> t(n), f(n), a(n), b(n);
  for (int k = 0; k < n; ++k) {
    t[k] = 0.01 * k;
    f[k] = std::exp(-t[k]) * std::sin(7.0 * t[k]);
  }
  for (auto rule : {IntegrationRule::Rectangle, IntegrationRule::Trapezoid, IntegrationRule::Simpson}) {
    ASSERT_TRUE(integrateCumulative(rule, t, f, 0.5, a).ok());
    ASSERT_TRUE(integrateCumulative(rule, 0.01, f, 0.5, b).ok());
    for (int k = 0; k < n; ++k) EXPECT_NEAR(a[k], b[k], 1e-13) << toString(rule) << " k=" << k;
  }
}

TEST(Integrate, ExactOnLowOrderPolynomials) {
  // Trapezoid is exact on linear integrands, Simpson (both branches) on quadratics.
  std::vector<double> t = {0.0, 0.1, 0.25, 0.3, 0.5, 0.55, 0.8};
  std::vector<double> lin(t.size()), quad(t.size()), F(t.size());
  for (size_t k = 0; k < t.size(); ++k) {
    lin[k] = 2.0 - 3.0 * t[k];
    quad[k] = 1.0 + t[k] - 4.0 * t[k] * t[k];
  }
  ASSERT_TRUE(integrateCumulative(IntegrationRule::Trapezoid, t, lin, 0.0, F).ok());
  for (size_t k = 0; k < t.size(); ++k) EXPECT_NEAR(F[k], 2.0 * t[k] - 1.5 * t[k] * t[k], 1e-14);
  ASSERT_TRUE(integrateCumulative(IntegrationRule::Simpson, t, quad, 0.0, F).ok());
  for (size_t k = 0; k < t.size(); ++k)
    EXPECT_NEAR(F[k], t[k] + 0.5 * t[k] * t[k] - 4.0 / 3.0 * t[k] * t[k] * t[k], 1e-14);
}

TEST(Integrate, TrapezoidMayWorkInPlace) {
  std::vector<double> t = {0, 1, 2, 3}, f = {1, 2, 3, 4};
  ASSERT_TRUE(integrateCumulative(IntegrationRule::Trapezoid, t, f, 0.0, f).ok());
  EXPECT_DOUBLE_EQ(f[3], 7.5);
}

TEST(Integrate, BadInputsGiveAStatusNamingTheSample) {
  std::vector<double> out(4);
  const std::vector<double> f = {1, 2, 3, 4};
  const std::vector<double> dup = {0, 1, 1, 2}, back = {0, 1, 0.5, 2}, good = {0, 1, 2, 3};
  auto r = integrateCumulative(IntegrationRule::Trapezoid, dup, f, 0.0, out);
  EXPECT_EQ(r.status, SeriesStatus::NonMonotonicTime);
  EXPECT_EQ(r.index, 2u);
  r = integrateCumulative(IntegrationRule::Trapezoid, back, f, 0.0, out);
  EXPECT_EQ(r.status, SeriesStatus::NonMonotonicTime);
  std::vector<double> nan = f;
  nan[1] = std::numeric_limits<double>::quiet_NaN();
  r = integrateCumulative(IntegrationRule::Simpson, good, nan, 0.0, out);
  EXPECT_EQ(r.status, SeriesStatus::NonFinite);
  EXPECT_EQ(r.index, 1u);
  std::vector<double> one = {1.0}, t1 = {0.0}, o1(1);
  EXPECT_EQ(integrateCumulative(IntegrationRule::Rectangle, t1, one, 0.0, o1).status, SeriesStatus::TooShort);
  std::vector<double> two = {1.0, 2.0}, t2 = {0.0, 1.0}, o2(2);
  EXPECT_EQ(integrateCumulative(IntegrationRule::Simpson, t2, two, 0.0, o2).status, SeriesStatus::TooShort);
  std::vector<double> small(3);
  EXPECT_EQ(integrateCumulative(IntegrationRule::Trapezoid, good, f, 0.0, small).status, SeriesStatus::SizeMismatch);
  EXPECT_EQ(integrateCumulative(IntegrationRule::Trapezoid, -1.0, f, 0.0, out).status, SeriesStatus::NonMonotonicTime);
}

TEST(Integrate, ParsesRuleNames) {
  EXPECT_EQ(parseEnum<IntegrationRule>("simpson"), IntegrationRule::Simpson);
  EXPECT_FALSE(parseEnum<IntegrationRule>("euler").has_value());
  EXPECT_EQ(enumChoices<IntegrationRule>(), "rectangle, trapezoid, simpson");
}

}  // namespace
}  // namespace hexapose::imu
