#include "hexapose/fusion/pose_corrector.hpp"

#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <random>

#include "alloc_counter.hpp"
#include "analytic_trajectory.hpp"
#include "hexapose/imu/gravity.hpp"
#include "hexapose/kinematics/inverse.hpp"

namespace hexapose {
namespace {

struct CorrectorRun {
  double fused_rms = 0.0;  // TCP position error of the fused estimate [m]
  double fk_rms = 0.0;     // TCP position error of the encoder FK alone [m]
  double fused_rot_rms = 0.0;
  int statuses_not_ok = 0;
  int max_fk_iterations = 0;
  Vec3 final_accel_bias = Vec3::Zero();
};

// 2 s of the analytic trajectory at 1 kHz through the corrector. The encoders read the
// true lengths plus white noise; the IMU reads the exact specific force plus a constant bias.
CorrectorRun runCorrector(double length_noise, const Vec3& accel_bias, double duration = 2.0) {
  const Geometry g = defaultMachineToolGeometry();
  const Vec3 g_b = imu::gravityInBase(g.site.latitude_rad, g.site.height_m);
  test::AnalyticTrajectory traj;
  traj.T0 = g.T_b_p_home;
  imu::ImuMount mount{g.T_p_i.R, g.T_p_i.p};
  fusion::CorrectorOptions options;
  options.strut_length_sigma = std::max(length_noise, 1e-7);
  options.ekf.accel_noise_density = 1e-4;
  options.ekf.gyro_noise_density = 1e-5;
  fusion::PoseCorrector corrector(g, options);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  auto measure = [&](double t) {
    StrutLengths l = inverseKinematics(g, traj.pose(t));
    for (int k = 0; k < 6; ++k) l[k] += length_noise * noise(rng);
    return l;
  };
  auto imuAt = [&](double t) {
    imu::ImuSample s = imu::exactImuSample(t, traj.motion(t), mount, g_b);
    s.f_i += accel_bias;
    return s;
  };
  // start at rest: the trajectory's velocity at t = 0 is not zero, so begin at the turning point
  const double t0 = 0.25 / traj.frequency;
  EXPECT_EQ(corrector.reset(imuAt(t0), measure(t0), g.T_b_p_home), fusion::CorrectorStatus::Ok);
  CorrectorRun run;
  const int n = static_cast<int>(duration * 1000);
  double sum_fused = 0, sum_fk = 0, sum_rot = 0;
  for (int k = 1; k <= n; ++k) {
    const double t = t0 + k * 1e-3;
    const Pose truth = traj.pose(t);
    fusion::CorrectorOutput out;
    const fusion::CorrectorStatus status = corrector.step(imuAt(t), measure(t), truth, &out);
    if (status != fusion::CorrectorStatus::Ok) {
      ++run.statuses_not_ok;
      std::printf("step %d: %s d2 %g\n", k, fusion::toString(status), corrector.ekf().lastMahalanobis2());
    }
    const Vec3 tcp_truth = truth.act(g.p_p_tcp);
    sum_fused += (out.p_b_tcp - tcp_truth).squaredNorm();
    sum_fk += (out.T_b_p_fk.act(g.p_p_tcp) - tcp_truth).squaredNorm();
    sum_rot += logSO3(truth.R.transpose() * out.T_b_p_fused.R).squaredNorm();
    run.max_fk_iterations = std::max(run.max_fk_iterations, out.fk.iterations);
  }
  run.fused_rms = std::sqrt(sum_fused / n);
  run.fk_rms = std::sqrt(sum_fk / n);
  run.fused_rot_rms = std::sqrt(sum_rot / n);
  run.final_accel_bias = corrector.ekf().bias().b_a;
  return run;
}

TEST(PoseCorrector, ExactSensorsGiveTheExactPose) {
  const CorrectorRun run = runCorrector(0.0, Vec3::Zero());
  EXPECT_EQ(run.statuses_not_ok, 0);
  EXPECT_LT(run.fused_rms, 1e-7);
  EXPECT_LT(run.fused_rot_rms, 1e-7);
  // the IMU prediction is so close that Newton needs at most two steps
  EXPECT_LE(run.max_fk_iterations, 2);
}

TEST(PoseCorrector, FusionBeatsNoisyEncodersAlone) {
  const CorrectorRun run = runCorrector(20e-6, Vec3::Zero());
  EXPECT_EQ(run.statuses_not_ok, 0);
  EXPECT_GT(run.fk_rms, 10e-6);  // the noise really reaches the FK pose
  EXPECT_LT(run.fused_rms, 0.5 * run.fk_rms) << "fused " << run.fused_rms << " fk " << run.fk_rms;
}

TEST(PoseCorrector, EstimatesAnAccelerometerBias) {
  const Vec3 bias(0.02, -0.03, 0.015);  // about 2-3 mg
  const CorrectorRun run = runCorrector(5e-6, bias, 4.0);
  EXPECT_EQ(run.statuses_not_ok, 0);
  EXPECT_LT((run.final_accel_bias - bias).norm(), 0.2 * bias.norm()) << run.final_accel_bias.transpose();
  EXPECT_LT(run.fused_rms, run.fk_rms);
}

TEST(PoseCorrector, CorrectionMovesThePlatformBackOntoTheCommand) {
  const Geometry g = defaultMachineToolGeometry();
  const Vec3 g_b = imu::gravityInBase(g.site.latitude_rad, g.site.height_m);
  fusion::CorrectorOptions options;
  options.strut_length_sigma = 1e-7;
  fusion::PoseCorrector corrector(g, options);
  // the machine sits 0.3 mm / 0.2 mrad off its command, at rest
  const Pose commanded = Pose::fromRpy(Vec3(0.01, -0.02, 0.03), g.T_b_p_home.p + Vec3(0.02, 0.01, -0.01));
  Vec6 xi_true;
  xi_true << 3e-4, -1e-4, 2e-4, 2e-4, 0.0, -1e-4;
  const Pose actual = retract(commanded, xi_true);
  const imu::ImuMount mount{g.T_p_i.R, g.T_p_i.p};
  const imu::RigidMotion at_rest{actual.R, Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  const StrutLengths l = inverseKinematics(g, actual);
  ASSERT_EQ(corrector.reset(imu::exactImuSample(0.0, at_rest, mount, g_b), l, commanded), fusion::CorrectorStatus::Ok);
  fusion::CorrectorOutput out;
  for (int k = 1; k <= 10; ++k) {
    ASSERT_EQ(corrector.step(imu::exactImuSample(k * 1e-3, at_rest, mount, g_b), l, commanded, &out),
              fusion::CorrectorStatus::Ok);
  }
  EXPECT_LT((out.xi_error - xi_true).norm(), 1e-9);
  // commanding l_cmd + dl moves the platform by Exp(-xi): back onto the command
  const StrutLengths corrected = inverseKinematics(g, commanded) + out.strut_corrections;
  EXPECT_LT((corrected - inverseKinematics(g, retract(commanded, -xi_true))).norm(), 1e-9);
  EXPECT_GT(out.strut_corrections.norm(), 1e-4);
}

TEST(PoseCorrector, StepAllocatesNothing) {
  const Geometry g = defaultMachineToolGeometry();
  const Vec3 g_b = imu::gravityInBase(g.site.latitude_rad, g.site.height_m);
  test::AnalyticTrajectory traj;
  traj.T0 = g.T_b_p_home;
  const imu::ImuMount mount{g.T_p_i.R, g.T_p_i.p};
  fusion::CorrectorOptions options;  // every optional stage on
  options.compliance = {60.0, 1.5e7};
  options.imu_delay = 1e-3;
  options.imu_band_limit_inverse = {2.93, -2.89, 0.96};
  fusion::PoseCorrector corrector(g, options);
  const double t0 = 0.25;
  ASSERT_EQ(corrector.reset(imu::exactImuSample(t0, traj.motion(t0), mount, g_b), inverseKinematics(g, traj.pose(t0)),
                            g.T_b_p_home),
            fusion::CorrectorStatus::Ok);
  fusion::CorrectorOutput out;
  const double t = t0 + 1e-3;
  const imu::ImuSample s = imu::exactImuSample(t, traj.motion(t), mount, g_b);
  const StrutLengths l = inverseKinematics(g, traj.pose(t));
  const std::size_t before = test::allocationCount();
  Eigen::internal::set_is_malloc_allowed(false);
  const fusion::CorrectorStatus status = corrector.step(s, l, traj.pose(t), &out);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(test::allocationCount() - before, 0u);
  EXPECT_EQ(status, fusion::CorrectorStatus::Ok);
}

TEST(PoseCorrector, BandLimitInverseKeepsTwoSamplesAndFallsBackToTheLead) {
  // The lead x + tau (x - x_prev) / dt written as the FIR {1 + tau / dt, -tau / dt, 0} must
  // step exactly as the lead does (the FIR sees the right samples), through a NaN IMU sample
  // and a missed sample (where the FIR falls back to the lead); a real inverse FIR changes
  // the steps.
  const Geometry g = defaultMachineToolGeometry();
  const Vec3 g_b = imu::gravityInBase(g.site.latitude_rad, g.site.height_m);
  test::AnalyticTrajectory traj;
  traj.T0 = g.T_b_p_home;
  const imu::ImuMount mount{g.T_p_i.R, g.T_p_i.p};
  const double dt = 1e-3, tau = 0.97e-3;
  fusion::CorrectorOptions lead;
  lead.imu_delay = tau;
  fusion::CorrectorOptions as_fir = lead;
  as_fir.imu_band_limit_inverse = {1.0 + tau / dt, -tau / dt, 0.0};
  fusion::CorrectorOptions inverse = lead;
  inverse.imu_band_limit_inverse = {2.93, -2.89, 0.96};
  fusion::PoseCorrector with_lead(g, lead), with_fir(g, as_fir), with_inverse(g, inverse);
  const std::array<fusion::PoseCorrector*, 3> correctors{&with_lead, &with_fir, &with_inverse};
  const double t0 = 0.25;
  for (fusion::PoseCorrector* c : correctors) {
    ASSERT_EQ(c->reset(imu::exactImuSample(t0, traj.motion(t0), mount, g_b), inverseKinematics(g, traj.pose(t0)),
                       g.T_b_p_home),
              fusion::CorrectorStatus::Ok);
  }
  double fir_vs_lead = 0.0, inverse_vs_lead = 0.0;
  for (int k = 1; k <= 120; ++k) {
    if (k == 60) continue;  // a missed sample
    const double t = t0 + k * dt;
    imu::ImuSample s = imu::exactImuSample(t, traj.motion(t), mount, g_b);
    if (k == 30) s.f_i.x() = std::numeric_limits<double>::quiet_NaN();
    const StrutLengths l = inverseKinematics(g, traj.pose(t));
    std::array<fusion::CorrectorOutput, 3> out;
    for (std::size_t i = 0; i < correctors.size(); ++i) correctors[i]->step(s, l, traj.pose(t), &out[i]);
    fir_vs_lead = std::max(fir_vs_lead, (out[1].T_b_p_fused.p - out[0].T_b_p_fused.p).norm());
    inverse_vs_lead = std::max(inverse_vs_lead, (out[2].T_b_p_fused.p - out[0].T_b_p_fused.p).norm());
  }
  EXPECT_LT(fir_vs_lead, 1e-12);
  EXPECT_GT(inverse_vs_lead, 1e-10);
}

TEST(PoseCorrector, BandLimitInverseReachesOnlyTheStrapdownAccelerometer) {
  // At rest, then a step in the specific force and the rate on the third sample (the first the
  // 3-tap FIR takes): the FIR passes the step with c0 = 2.93 where the lead gives 1 + tau / dt,
  // so the strapdown's position prediction moves; the gyro and the flex prediction keep the
  // lead: the same attitude, the same strut flex (up to the predicted pose's effect through J).
  const Geometry g = defaultMachineToolGeometry();
  const Vec3 g_b = imu::gravityInBase(g.site.latitude_rad, g.site.height_m);
  const imu::ImuMount mount{g.T_p_i.R, g.T_p_i.p};
  const imu::RigidMotion at_rest{g.T_b_p_home.R, Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  const StrutLengths l = inverseKinematics(g, g.T_b_p_home);
  fusion::CorrectorOptions lead;
  lead.compliance = {60.0, 1.5e7};
  lead.imu_delay = 0.97e-3;
  lead.stationary_updates = false;  // the flex from the accelerometer, not from gravity at rest
  fusion::CorrectorOptions inverse = lead;
  inverse.imu_band_limit_inverse = {2.93, -2.89, 0.96};
  fusion::PoseCorrector with_lead(g, lead), with_inverse(g, inverse);
  const double dt = 1e-3;
  for (fusion::PoseCorrector* c : {&with_lead, &with_inverse}) {
    ASSERT_EQ(c->reset(imu::exactImuSample(0.0, at_rest, mount, g_b), l, g.T_b_p_home), fusion::CorrectorStatus::Ok);
  }
  fusion::CorrectorOutput a, b;
  for (int k = 1; k <= 2; ++k) {
    imu::ImuSample s = imu::exactImuSample(k * dt, at_rest, mount, g_b);
    if (k == 2) {
      s.f_i += Vec3(0.5, -0.3, 0.2);
      s.w_i += Vec3(0.01, 0.02, -0.01);
    }
    with_lead.step(s, l, g.T_b_p_home, &a);
    with_inverse.step(s, l, g.T_b_p_home, &b);
  }
  EXPECT_GT((b.T_b_p_predicted.p - a.T_b_p_predicted.p).norm(), 1e-8);   // the FIR reached the strapdown
  EXPECT_LT((b.T_b_p_predicted.R - a.T_b_p_predicted.R).norm(), 1e-14);  // not the gyro
  EXPECT_LT((b.strut_flex - a.strut_flex).norm(), 1e-9);                 // nor the flex (the FIR's step there: ~1e-6 m)
  EXPECT_GT(a.strut_flex.norm(), 1e-6);                                  // there is a flex to compare
}

TEST(PoseCorrector, BadInputsGiveAStatus) {
  const Geometry g = defaultMachineToolGeometry();
  fusion::PoseCorrector corrector(g);
  fusion::CorrectorOutput out;
  const imu::ImuSample rest{0.0, Vec3(0, 0, 9.81), Vec3::Zero()};
  const StrutLengths l = inverseKinematics(g, g.T_b_p_home);
  EXPECT_EQ(corrector.step(rest, l, g.T_b_p_home, &out), fusion::CorrectorStatus::NotInitialised);
  ASSERT_EQ(corrector.reset(rest, l, g.T_b_p_home), fusion::CorrectorStatus::Ok);
  imu::ImuSample bad = rest;
  bad.t = 1e-3;
  bad.w_i.y() = std::numeric_limits<double>::quiet_NaN();
  // a NaN IMU sample: the previous one is held, the struts still update, the outputs are finite
  EXPECT_EQ(corrector.step(bad, l, g.T_b_p_home, &out), fusion::CorrectorStatus::ImuFault);
  EXPECT_TRUE(out.T_b_p_fused.allFinite() && out.strut_corrections.allFinite());
  imu::ImuSample back_in_time = rest;
  back_in_time.t = -1e-3;
  EXPECT_EQ(corrector.step(back_in_time, l, g.T_b_p_home, &out), fusion::CorrectorStatus::BadTimeStep);
  EXPECT_TRUE(out.T_b_p_fused.allFinite() && out.strut_corrections.allFinite());
  // an unreachable strut: the encoder FK fails, that strut fails its gate, the others update
  imu::ImuSample next = rest;
  next.t = 2e-3;
  StrutLengths unreachable = l;
  unreachable[0] += 0.6;
  EXPECT_EQ(corrector.step(next, unreachable, g.T_b_p_home, &out), fusion::CorrectorStatus::StrutSkipped);
  EXPECT_FALSE(out.fk.converged());
  EXPECT_EQ(out.struts_used, 5);
  EXPECT_TRUE(out.T_b_p_fused.allFinite());
}

TEST(Ekf, OptionsAreChecked) {
  fusion::EkfOptions o;
  std::string why;
  EXPECT_TRUE(o.isValid(&why));
  o.accel_noise_density = -1.0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_FALSE(why.empty());
  fusion::CorrectorOptions c;
  EXPECT_TRUE(c.isValid(&why));
  c.imu_delay = -1e-3;
  EXPECT_FALSE(c.isValid(&why));
  EXPECT_NE(why.find("imu_delay"), std::string::npos);
  c = {};
  c.compliance.strut_stiffness = -1.0;
  EXPECT_FALSE(c.isValid(&why));
}

TEST(PoseCorrector, ComplianceModelPredictsTheInertialFlex) {
  // The predicted flex is J^-T (m R^T (a - g), 0) / k: at rest the weight's, under an
  // acceleration the weight's plus the inertia's (the legacy one-mass, one-stiffness form).
  const Geometry g = defaultMachineToolGeometry();
  const Vec3 g_b = imu::gravityInBase(g.site.latitude_rad, g.site.height_m);
  fusion::CorrectorOptions options;
  options.compliance = {60.0, 1.5e7};
  fusion::PoseCorrector corrector(g, options);
  const imu::ImuMount mount{g.T_p_i.R, g.T_p_i.p};
  const imu::RigidMotion rest{g.T_b_p_home.R, Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  const StrutLengths l = inverseKinematics(g, g.T_b_p_home);
  ASSERT_EQ(corrector.reset(imu::exactImuSample(0.0, rest, mount, g_b), l, g.T_b_p_home), fusion::CorrectorStatus::Ok);
  auto expected = [&](const Pose& T, const Vec3& a_b) {
    Mat66 J;
    inverseKinematics(g, T, nullptr, &J);
    Vec6 wrench;
    wrench << 60.0 * (T.R.transpose() * (a_b - g_b)), Vec3::Zero();
    return StrutLengths(J.transpose().partialPivLu().solve(wrench) / 1.5e7);
  };
  fusion::CorrectorOutput out;
  corrector.step(imu::exactImuSample(1e-3, rest, mount, g_b), l, g.T_b_p_home, &out);
  EXPECT_LT((out.strut_flex - expected(out.T_b_p_predicted, Vec3::Zero())).cwiseAbs().maxCoeff(), 1e-9);
  imu::RigidMotion accelerating = rest;
  accelerating.a_b_p = Vec3(3.0, 0.0, 0.0);
  corrector.step(imu::exactImuSample(2e-3, accelerating, mount, g_b), l, g.T_b_p_home, &out);
  const StrutLengths inertial = out.strut_flex - expected(out.T_b_p_predicted, Vec3::Zero());
  EXPECT_LT((out.strut_flex - expected(out.T_b_p_predicted, Vec3(3.0, 0.0, 0.0))).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(inertial.cwiseAbs().maxCoeff(), 1e-6);  // micrometres of flex at 3 m/s^2
}

}  // namespace
}  // namespace hexapose
