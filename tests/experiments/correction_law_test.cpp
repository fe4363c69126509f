// The correction law (fusion/correction_law.hpp) on the linearised strut loop its margins
// describe: one-sample delay, zero-order hold, 30 Hz servo, 40 Hz strut mode.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <numbers>

#include "alloc_counter.hpp"
#include "hexapose/fusion/correction_law.hpp"
#include "hexapose/kinematics/inverse.hpp"

using namespace hexapose;

namespace {

constexpr double kT = 1e-3;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

fusion::LoopPlant singleModePlant() {
  fusion::LoopPlant p;
  p.sample_period = kT;
  p.servo_bandwidth_hz = 30.0;
  p.mode_hz.setConstant(40.0);
  p.damping_ratio.setConstant(0.03);
  return p;
}

fusion::MachineModel model() {
  return fusion::nominalMachineModel(60.0, Vec3(2.0, 2.0, 3.5), 1.47e7, 2.0 * 0.03 * 1.47e7 / (kTwoPi * 40.0), 0.0,
                                     Vec3(0.0, 0.0, 0.02));
}

/// The law at the home pose on six identical, decoupled linear struts:
///   l_m' = w_s (u - l_m),  l'' = w_n^2 (l_m - l) + 2 zeta w_n (l_m' - l'),
/// the estimator reporting the strut error e = l + e0 (e0 a constant injected error), the
/// correction of cycle i held over [t_i+1, t_i+2). Returns e of strut 1 at every cycle.
std::vector<double> simulateLinearLoop(const fusion::CorrectionLawOptions& options, double e0, double seconds) {
  const Geometry geometry = defaultMachineToolGeometry();
  const Pose T_home = geometry.T_b_p_home;
  Mat66 J;
  inverseKinematics(geometry, T_home, nullptr, &J);
  const Eigen::PartialPivLU<Mat66> J_lu(J);
  fusion::CorrectionLaw law(geometry, model(), Vec3(0.0, 0.0, -9.81), options);
  law.reset(T_home);
  const fusion::LoopPlant p = singleModePlant();
  const double w_s = kTwoPi * p.servo_bandwidth_hz, w_n = kTwoPi * p.mode_hz[0], zeta = p.damping_ratio[0];
  StrutLengths l_m = StrutLengths::Zero(), l = StrutLengths::Zero(), dl = StrutLengths::Zero();
  StrutLengths applied = StrutLengths::Zero(), pending = StrutLengths::Zero();
  std::vector<double> e_out;
  const int cycles = static_cast<int>(seconds / kT);
  constexpr int kSub = 20;
  const double h = kT / kSub;
  for (int i = 0; i < cycles; ++i) {
    const StrutLengths e = l + StrutLengths::Constant(e0);
    e_out.push_back(e[0]);
    fusion::CorrectionInput in;
    in.T_b_p_commanded = T_home;
    in.xi_error = J_lu.solve(e);
    fusion::CorrectionOutput out;
    law.step(in, &out);
    applied = pending;  // the correction returned at cycle i - 1 acts from t_i on
    pending = out.correction;
    for (int k = 0; k < kSub; ++k) {  // semi-implicit Euler, 20 sub-steps per cycle
      const StrutLengths dl_m = w_s * (applied - l_m);
      l_m += h * dl_m;
      const StrutLengths ddl = w_n * w_n * (l_m - l) + 2.0 * zeta * w_n * (dl_m - dl);
      dl += h * ddl;
      l += h * dl;
    }
  }
  return e_out;
}

double maxAbs(const std::vector<double>& v, double t0, double t1) {
  double m = 0.0;
  for (size_t i = static_cast<size_t>(t0 / kT); i < static_cast<size_t>(t1 / kT) && i < v.size(); ++i) {
    m = std::max(m, std::abs(v[i]));
  }
  return m;
}

fusion::CorrectionLawOptions feedbackOnly(double integral_gain) {
  fusion::CorrectionLawOptions o;
  o.integral_gain = integral_gain;
  o.integral_deadband = 0.0;
  o.max_correction = 1.0;
  o.max_correction_rate = 1e3;
  return o;
}

}  // namespace

TEST(CorrectionLaw, IntegralRemovesAConstantErrorWithinItsTimeConstant) {
  const double K_i = 2.0, tau = 1.0 / K_i, e0 = 50e-6;
  const std::vector<double> e = simulateLinearLoop(feedbackOnly(K_i), e0, 5.0 * tau + 0.01);
  // First order with time constant 1 / K_i, behind a few ms of delay and servo lag.
  EXPECT_NEAR(e[static_cast<size_t>(tau / kT)] / e0, std::exp(-1.0), 0.03);
  EXPECT_LT(std::abs(e[static_cast<size_t>(3.0 * tau / kT)]) / e0, 0.06);
  EXPECT_LT(std::abs(e.back()) / e0, 0.01);
}

TEST(CorrectionLaw, DeadBandLeavesSmallErrorsAlone) {
  fusion::CorrectionLawOptions o = feedbackOnly(2.0);
  o.integral_deadband = 10e-6;
  const std::vector<double> small = simulateLinearLoop(o, 8e-6, 1.0);
  EXPECT_EQ(small.back(), 8e-6);
  const std::vector<double> large = simulateLinearLoop(o, 50e-6, 4.0);
  EXPECT_NEAR(large.back(), 10e-6, 0.5e-6);  // removed down to the band
}

TEST(CorrectionLaw, MarginsScaleWithTheGainAndMatchTheTimeDomainLoop) {
  const fusion::LoopPlant p = singleModePlant();
  fusion::CorrectionLawOptions o = feedbackOnly(1.0);
  const fusion::LoopMargins m1 = fusion::loopMargins(p, o);
  o.integral_gain = 2.0;
  const fusion::LoopMargins m2 = fusion::loopMargins(p, o);
  EXPECT_NEAR(m1.gain_margin_db - m2.gain_margin_db, 20.0 * std::log10(2.0), 1e-6);
  EXPECT_NEAR(m1.gain_margin_hz, m2.gain_margin_hz, 1e-9);
  EXPECT_GT(m1.phase_margin_deg, 85.0);  // an integrator crossing at 0.16 Hz
  EXPECT_LT(m1.phase_margin_deg, 90.0);
  // The phase reaches -180 deg just below the 40 Hz mode (servo and delay lag + the mode).
  EXPECT_GT(m1.gain_margin_hz, 30.0);
  EXPECT_LT(m1.gain_margin_hz, 40.0);
  // The gain that leaves 0 dB: below it the linear loop rings down, above it it grows.
  const double K_critical = 1.0 * std::pow(10.0, m1.gain_margin_db / 20.0);
  const std::vector<double> stable = simulateLinearLoop(feedbackOnly(0.8 * K_critical), 50e-6, 2.0);
  EXPECT_LT(maxAbs(stable, 1.5, 2.0), 0.2 * maxAbs(stable, 0.05, 0.5));
  const std::vector<double> unstable = simulateLinearLoop(feedbackOnly(1.25 * K_critical), 50e-6, 2.0);
  EXPECT_GT(maxAbs(unstable, 1.5, 2.0), 10.0 * maxAbs(unstable, 0.05, 0.5));
}

TEST(CorrectionLaw, CheckLoopNamesTheOffendingGain) {
  const fusion::LoopPlant p = singleModePlant();
  std::string why;
  fusion::LoopMargins m;
  EXPECT_TRUE(fusion::checkLoop(p, feedbackOnly(0.5), 6.0, 45.0, &m, &why)) << why;
  EXPECT_GT(m.gain_margin_db, 6.0);
  EXPECT_FALSE(fusion::checkLoop(p, feedbackOnly(30.0), 6.0, 45.0, &m, &why));
  EXPECT_NE(why.find("integral_gain 30"), std::string::npos) << why;
  fusion::CorrectionLawOptions d = feedbackOnly(0.0);
  d.damping_gain = 0.01;
  EXPECT_FALSE(fusion::checkLoop(p, d, 6.0, 45.0, &m, &why));
  EXPECT_NE(why.find("damping_gain 0.01"), std::string::npos) << why;
}

TEST(CorrectionLaw, FeedForwardIsTheFlexOfTheCommandedAcceleration) {
  const Geometry geometry = defaultMachineToolGeometry();
  const fusion::MachineModel m = model();
  fusion::CorrectionLawOptions o;
  o.integral_gain = 0.0;
  fusion::CorrectionLaw law(geometry, m, Vec3(0.0, 0.0, -9.81), o);
  const Pose T0 = geometry.T_b_p_home;
  law.reset(T0);
  const Vec3 a(2.0, -1.0, 0.5);  // constant acceleration from rest [m/s^2]
  fusion::CorrectionOutput out;
  for (int i = 1; i <= 20; ++i) {
    const double t = i * kT;
    fusion::CorrectionInput in;
    in.T_b_p_commanded = T0;
    in.T_b_p_commanded.p += 0.5 * a * t * t;
    ASSERT_EQ(law.step(in, &out), fusion::CorrectionStatus::Ok);
  }
  // The flex at the middle sample; the lead adds (1/w_s + 2.5 T) times its (tiny) rate.
  Pose T_mid = T0;
  T_mid.p += 0.5 * a * (19 * kT) * (19 * kT);
  Mat66 J;
  inverseKinematics(geometry, T_mid, nullptr, &J);
  fusion::PlatformLoad load;
  load.f_p_cg = T_mid.R.transpose() * a;
  StrutLengths flex;
  ASSERT_TRUE(fusion::strutFlex(m.flex, J, load, &flex));
  EXPECT_GT(flex.cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((out.feed_forward - flex).cwiseAbs().maxCoeff(), 0.01 * flex.cwiseAbs().maxCoeff());
  EXPECT_EQ(out.correction, out.feed_forward);
}

TEST(CorrectionLaw, StepAllocatesNothingAndHandlesBadInput) {
  const Geometry geometry = defaultMachineToolGeometry();
  fusion::CorrectionLaw law(geometry, model(), Vec3(0.0, 0.0, -9.81), {});
  fusion::CorrectionInput in;
  in.T_b_p_commanded = geometry.T_b_p_home;
  fusion::CorrectionOutput out;
  EXPECT_EQ(law.step(in, &out), fusion::CorrectionStatus::NotInitialised);
  law.reset(geometry.T_b_p_home);
  in.xi_error[0] = 20e-6;
  const auto before = test::allocationCount();
  for (int i = 0; i < 100; ++i) law.step(in, &out);
  EXPECT_EQ(test::allocationCount() - before, 0u);
  const StrutLengths last = out.correction;
  in.xi_error[2] = std::nan("");
  EXPECT_EQ(law.step(in, &out), fusion::CorrectionStatus::NonFinite);
  EXPECT_EQ(out.correction, last);
  in.xi_error[2] = 0.0;
  in.estimate_valid = false;
  EXPECT_EQ(law.step(in, &out), fusion::CorrectionStatus::IntegratorHeld);
  EXPECT_EQ(out.integral, last);
  // Clamp and rate limit.
  fusion::CorrectionLawOptions o;
  o.integral_gain = 1e3;
  o.integral_deadband = 0.0;
  o.max_correction_rate = 1e-3;  // 1 um per cycle
  fusion::CorrectionLaw fast(geometry, model(), Vec3(0.0, 0.0, -9.81), o);
  fast.reset(geometry.T_b_p_home);
  in.estimate_valid = true;
  in.xi_error.setZero();
  in.xi_error[2] = 1e-3;
  EXPECT_EQ(fast.step(in, &out), fusion::CorrectionStatus::Limited);
  EXPECT_LE(out.correction.cwiseAbs().maxCoeff(), 1e-6 + 1e-15);
  std::string why;
  o.integral_gain = -1.0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("integral_gain"), std::string::npos);
}

namespace {

/// The TCP position displacement [m, in p] of strut-length errors at the pose of Jacobian J
/// (the metric of the static sag correction's split, correction_law.hpp).
Vec3 tcpOf(const Mat66& J, const Vec3& p_p_tcp, const StrutLengths& lengths) {
  const Vec6 xi = Eigen::PartialPivLU<Mat66>(J).solve(lengths);
  return xi.head<3>() + xi.tail<3>().cross(p_p_tcp);
}

/// The static sag correction at rest at T (the lead and damping terms vanish there).
fusion::CorrectionOutput staticCorrection(const Geometry& geometry, const fusion::MachineModel& m,
                                          const fusion::CorrectionLawOptions& o, const Pose& T) {
  fusion::CorrectionLaw law(geometry, m, Vec3(0.0, 0.0, -9.81), o);
  law.reset(T);
  fusion::CorrectionInput in;
  in.T_b_p_commanded = T;
  fusion::CorrectionOutput out;
  for (int i = 0; i < 5; ++i) EXPECT_EQ(law.step(in, &out), fusion::CorrectionStatus::Ok);
  return out;
}

}  // namespace

TEST(CorrectionLaw, StaticSagCorrectionIsNoWorseWhenTheComplianceIsOffByTheTolerance) {
  // A machine unlike its drawing (struts within +-20 % of the nominal stiffness, the CoM 45 mm
  // off, 3 % more mass) under the controller's nominal sag feed-forward S; the controller's
  // model is that truth with its compliance scaled by f. The true static error at rest is
  // F_true - S; the correction u must leave |F_true - S - u| <= |F_true - S| at the TCP for
  // every f within the tolerance, at several poses; with tolerance 0 (the model trusted) it is
  // u = F - S, which a 30 % error turns against the machine.
  const Geometry geometry = defaultMachineToolGeometry();
  const double k = 1.47e7, mass = 60.0;
  fusion::MachineModel truth = model();
  const Vec6 stiffness_factor = (Vec6() << 1.14, 0.87, 1.06, 0.92, 1.18, 0.83).finished();
  truth.flex.mass_over_stiffness = (61.8 / k) * stiffness_factor.cwiseInverse();
  truth.flex.p_p_cg = Vec3(0.018, -0.024, 0.035);
  truth.sag = {mass, k};
  const Vec3 g_b(0.0, 0.0, -9.81);
  Pose tilted = geometry.T_b_p_home;
  tilted.R = expSO3(Vec3(0.035, 0.0, 0.0));
  tilted.p += Vec3(-0.05, 0.03, 0.0);
  fusion::CorrectionLawOptions robust;
  robust.integral_gain = 0.0;
  robust.static_sag_correction = true;
  robust.compliance_tolerance = 0.3;  // the robustness requirement
  fusion::CorrectionLawOptions trusted = robust;
  trusted.compliance_tolerance = 0.0;
  bool trusted_worse_somewhere = false;
  for (const Pose& T : {geometry.T_b_p_home, tilted}) {
    Mat66 J;
    inverseKinematics(geometry, T, nullptr, &J);
    StrutLengths F_true, S;
    fusion::PlatformLoad weight;
    weight.f_p_cg = -(T.R.transpose() * g_b);
    ASSERT_TRUE(fusion::strutFlex(truth.flex, J, weight, &F_true));
    ASSERT_TRUE(fusion::sagFeedForward(truth.sag, T, J, g_b, &S));
    const double uncorrected = tcpOf(J, geometry.p_p_tcp, F_true - S).norm();
    EXPECT_GT(uncorrected, 0.5e-6);
    for (const double f : {0.7, 0.85, 1.0, 1.15, 1.3}) {
      fusion::MachineModel m = truth;
      m.flex.mass_over_stiffness *= f;
      const fusion::CorrectionOutput u = staticCorrection(geometry, m, robust, T);
      EXPECT_EQ(u.feed_forward, u.static_sag);
      const double corrected = tcpOf(J, geometry.p_p_tcp, F_true - S - u.static_sag).norm();
      EXPECT_LE(corrected, uncorrected) << "f = " << f << ", beta = " << u.sag_ratio;
      const fusion::CorrectionOutput all = staticCorrection(geometry, m, trusted, T);
      StrutLengths F;
      ASSERT_TRUE(fusion::strutFlex(m.flex, J, weight, &F));
      EXPECT_LT((all.static_sag - (F - S)).cwiseAbs().maxCoeff(), 1e-12);
      if (tcpOf(J, geometry.p_p_tcp, F_true - S - all.static_sag).norm() > uncorrected) trusted_worse_somewhere = true;
    }
  }
  EXPECT_TRUE(trusted_worse_somewhere) << "the case the tolerance exists for";
  // Without a sag feed-forward nothing can flip: the whole weight flex is corrected.
  fusion::MachineModel no_sag = truth;
  no_sag.sag = {};
  const fusion::CorrectionOutput u = staticCorrection(geometry, no_sag, robust, geometry.T_b_p_home);
  StrutLengths F;
  Mat66 J;
  inverseKinematics(geometry, geometry.T_b_p_home, nullptr, &J);
  fusion::PlatformLoad weight;
  weight.f_p_cg = -g_b;
  ASSERT_TRUE(fusion::strutFlex(no_sag.flex, J, weight, &F));
  EXPECT_LT((u.static_sag - F).cwiseAbs().maxCoeff(), 1e-12);
  // The default tolerance: three sigma of the model's common compliance factor (30 % priors
  // on six struts: 0.9 / sqrt(6)); a model without sigmas is trusted.
  fusion::CorrectionLawOptions from_sigma = robust;
  from_sigma.compliance_tolerance = -1.0;
  EXPECT_NEAR(fusion::CorrectionLaw(geometry, model(), g_b, from_sigma).complianceTolerance(), 0.9 / std::sqrt(6.0),
              1e-12);
  fusion::MachineModel known = model();
  known.sigma.mass_over_stiffness.setZero();
  EXPECT_EQ(fusion::CorrectionLaw(geometry, known, g_b, from_sigma).complianceTolerance(), 0.0);
  std::string why;
  robust.compliance_tolerance = 1.0;
  EXPECT_FALSE(robust.isValid(&why));
  EXPECT_NE(why.find("compliance_tolerance"), std::string::npos) << why;
}
