#include "hexapose/imu/reconstruct.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/sim/strut_bed.hpp"
#include "move_fixture.hpp"

namespace hexapose::imu {
namespace {

using testing::minimumJerkMove;
using testing::rms;

void trapezoid(const std::vector<double>& t, const std::vector<double>& a, std::vector<double>* v,
               std::vector<double>* x) {
  v->resize(a.size());
  x->resize(a.size());
  ASSERT_TRUE(integrateCumulative(IntegrationRule::Trapezoid, t, a, 0.0, *v).ok());
  ASSERT_TRUE(integrateCumulative(IntegrationRule::Trapezoid, t, *v, 0.0, *x).ok());
}

TEST(Reconstruct, LinearRemovesAConstantBiasExactly) {
  const auto m = minimumJerkMove();
  std::vector<double> biased = m.a;
  for (double& a : biased) a += 0.037;  // a constant bias [m/s^2]
  std::vector<double> v0, x0, v1, x1;
  trapezoid(m.t, m.a, &v0, &x0);
  trapezoid(m.t, biased, &v1, &x1);
  const size_t n = m.t.size();
  std::vector<double> vc0(n), xc0(n), vc1(n), xc1(n);
  ASSERT_TRUE(reconstructLinear(m.t, v0, x0, 0, n - 1, vc0, xc0).ok());
  const ReconstructionSummary s = reconstructLinear(m.t, v1, x1, 0, n - 1, vc1, xc1);
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s.p1, 0.037, 1e-12);
  for (size_t k = 0; k < n; ++k) {
    EXPECT_NEAR(vc1[k], vc0[k], 1e-13);
    EXPECT_NEAR(xc1[k], xc0[k], 1e-13);
  }
  // Before correction the bias costs 0.037 * 2.5^2 / 2 = 116 mm at the end; after, the
  // trapezoid's own error on the true move remains (micrometres).
  EXPECT_GT(std::abs(x1.back() - m.x.back()), 0.1);
  EXPECT_LT(std::abs(xc1.back() - m.x.back()), 1e-5);
}

TEST(Reconstruct, LeavesABiasFreeMoveUntouched) {
  const auto m = minimumJerkMove();
  const size_t n = m.t.size();
  std::vector<double> vc(n), xc(n);
  const ReconstructionSummary s = reconstructLinear(m.t, m.v, m.x, 0, n - 1, vc, xc);
  ASSERT_TRUE(s.ok());
  for (size_t k = 0; k < n; ++k) {
    EXPECT_EQ(vc[k], m.v[k]);
    EXPECT_EQ(xc[k], m.x[k]);
  }
  ASSERT_TRUE(reconstructQuadratic(m.t, m.v, m.x, 0, n - 1, m.x.back(), vc, xc).ok());
  for (size_t k = 0; k < n; ++k) EXPECT_NEAR(xc[k], m.x[k], 1e-15);
}

TEST(Reconstruct, EquationsEightAndNineOnAWindow) {
  // Written out literally: v_c = v + tau (v0 - vT)/T - v0, x_c = x + tau^2 (v0 - vT)/(2T) - v0 tau - x0.
  const auto m = minimumJerkMove();
  std::vector<double> a = m.a, v, x;
  for (size_t k = 0; k < a.size(); ++k) a[k] += 0.01 + 0.002 * m.t[k];
  trapezoid(m.t, a, &v, &x);
  size_t b = 0, e = 0;
  ASSERT_TRUE(windowIndices(m.t, 0.4, 1.9, &b, &e).ok());
  EXPECT_EQ(b, 400u);
  EXPECT_EQ(e, 1900u);
  const size_t n = m.t.size();
  std::vector<double> vc(n), xc(n);
  ASSERT_TRUE(reconstructLinear(m.t, v, x, b, e, vc, xc).ok());
  const double T = m.t[e] - m.t[b], v0 = v[b], vT = v[e], x0 = x[b];
  for (size_t k = b; k <= e; ++k) {
    const double tau = m.t[k] - m.t[b];
    EXPECT_NEAR(vc[k], v[k] + tau * (v0 - vT) / T - v0, 1e-15);
    EXPECT_NEAR(xc[k], x[k] + tau * tau * (v0 - vT) / (2 * T) - v0 * tau - x0, 1e-15);
  }
  for (size_t k = 0; k < b; ++k) EXPECT_EQ(xc[k], 0.0);
  for (size_t k = e + 1; k < n; ++k) EXPECT_EQ(xc[k], xc[e]);
}

TEST(Reconstruct, QuadraticRemovesABiasRampGivenTheEndDisplacement) {
  const auto m = minimumJerkMove();
  std::vector<double> a = m.a, v, x, v_ref, x_ref;
  for (size_t k = 0; k < a.size(); ++k) a[k] += 0.02 + 0.01 * m.t[k];  // bias and its drift
  trapezoid(m.t, a, &v, &x);
  trapezoid(m.t, m.a, &v_ref, &x_ref);
  const size_t n = m.t.size();
  std::vector<double> vl(n), xl(n), vq(n), xq(n);
  ASSERT_TRUE(reconstructLinear(m.t, v, x, 0, n - 1, vl, xl).ok());
  ASSERT_TRUE(reconstructQuadratic(m.t, v, x, 0, n - 1, m.x.back(), vq, xq).ok());
  EXPECT_LT(rms(xq, m.x), 2e-6);
  EXPECT_GT(rms(xl, m.x), 20 * rms(xq, m.x));
  EXPECT_NEAR(xq.back(), m.x.back(), 1e-12);
}

TEST(Reconstruct, WindowOutsideTheRecordIsAnError) {
  const auto m = minimumJerkMove();
  size_t b, e;
  EXPECT_EQ(windowIndices(m.t, -1.0, 1.0, &b, &e).status, SeriesStatus::OutsideRecord);
  EXPECT_EQ(windowIndices(m.t, 1.0, 9.0, &b, &e).status, SeriesStatus::OutsideRecord);
  EXPECT_EQ(windowIndices(m.t, 1.0, 0.5, &b, &e).status, SeriesStatus::OutsideRecord);
  EXPECT_EQ(windowIndices(m.t, 1.0, 1.0015, &b, &e).status, SeriesStatus::TooShort);
}

TEST(RestDetect, FindsTheMoveOfANoisyBiasedRecord) {
  const auto m = minimumJerkMove();
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 2e-3);
  std::vector<double> a = m.a;
  for (double& v : a) v += 0.05 + noise(rng);
  const RestDetectSummary s = detectMoveWindow(m.t, a);
  ASSERT_TRUE(s.ok()) << toString(s.status);
  EXPECT_LE(s.window.t0, m.t_start);
  EXPECT_GE(s.window.t0, m.t_start - 0.1);
  EXPECT_GE(s.window.t1, m.t_end);
  EXPECT_LE(s.window.t1, m.t_end + 0.1);
  EXPECT_NEAR(s.window.rest_level_before, 0.05, 1e-3);
  EXPECT_NEAR(s.window.noise_sigma, 2e-3, 8e-4);  // a robust estimate from 200 differences
}

TEST(RestDetect, NoRestIsAnError) {
  const auto m = minimumJerkMove(0.1, 1000.0, 0.0, 1.2, 0.8);  // starts moving at once
  EXPECT_EQ(detectMoveWindow(m.t, m.a).status, SeriesStatus::NoRestBefore);
  const auto e = minimumJerkMove(0.1, 1000.0, 0.5, 1.2, 0.0);  // ends moving
  EXPECT_EQ(detectMoveWindow(e.t, e.a).status, SeriesStatus::NoRestAfter);
  std::vector<double> t(500), a(500, 0.0);
  for (int k = 0; k < 500; ++k) t[k] = k * 1e-3;
  EXPECT_EQ(detectMoveWindow(t, a).status, SeriesStatus::NoMove);
  // Constant acceleration at the end is steady but not rest.
  std::vector<double> ac = a;
  for (int k = 250; k < 500; ++k) ac[k] = 1.0;
  EXPECT_EQ(detectMoveWindow(t, ac).status, SeriesStatus::NoRestAfter);
  std::vector<double> ts = {0, 0.001, 0.002}, as = {0, 0, 0};
  EXPECT_EQ(detectMoveWindow(ts, as).status, SeriesStatus::TooShort);
}

TEST(ReduceChain, DefaultsAreThePaperChainAndReconstructionNeedsRest) {
  const auto m = minimumJerkMove();
  std::vector<double> a = m.a;
  for (double& v : a) v += 0.03;
  ReduceOptions o;
  ReduceResult r = reduceMotion({m.t, a, {}}, o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_GT(r.fir_taps, 10u);
  EXPECT_LT(rms(r.x, m.x), 1e-5);
  // A record that ends while moving cannot be reconstructed: a clear error, not a wrong answer.
  const auto cut = minimumJerkMove(0.1, 1000.0, 0.5, 1.2, 0.0);
  r = reduceMotion({cut.t, cut.a, {}}, o);
  EXPECT_EQ(r.status, SeriesStatus::NoRestAfter);
  EXPECT_NE(r.message.find("rest"), std::string::npos);
  // Non-monotonic time and NaN name the sample.
  std::vector<double> t = m.t;
  t[10] = t[9];
  r = reduceMotion({t, a, {}}, o);
  EXPECT_EQ(r.status, SeriesStatus::NonMonotonicTime);
  EXPECT_EQ(r.index, 10u);
  std::vector<double> an = a;
  an[20] = std::numeric_limits<double>::quiet_NaN();
  r = reduceMotion({m.t, an, {}}, o);
  EXPECT_EQ(r.status, SeriesStatus::NonFinite);
  EXPECT_EQ(r.index, 20u);
}

}  // namespace
}  // namespace hexapose::imu

namespace hexapose::imu {
namespace {

TEST(RestDetect, FindsTheMoveOnSimulatedStrutRuns) {
  const io::ScenarioConfig c = io::loadScenario(HEXAPOSE_SOURCE_DIR "/config/scenarios/strut-100mm.yaml");
  ASSERT_TRUE(c.strut_bed);
  const sim::StrutBedScenario& s = *c.strut_bed;
  const double t_start = s.rest_before, t_end = s.rest_before + sim::Profile(s.distance, s.profile).duration();
  for (int run = 0; run < 3; ++run) {
    const sim::StrutRunResult r = sim::runStrutTestBed(s, c.seed, run);
    ASSERT_TRUE(r.summary.ok()) << r.summary.message;
    const RestDetectSummary d = detectMoveWindow(r.t, r.accel);
    ASSERT_TRUE(d.ok()) << toString(d.status);
    // The window holds the whole commanded move and the strut's 40 Hz ringing after it, and
    // leaves most of the rest periods as rest.
    EXPECT_LE(d.window.t0, t_start);
    EXPECT_GE(d.window.t0, t_start - 0.05);
    EXPECT_GE(d.window.t1, t_end);
    EXPECT_LE(d.window.t1, t_end + 0.5);
  }
}

}  // namespace
}  // namespace hexapose::imu
