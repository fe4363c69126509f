#include "hexapose/sim/hexapod.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "hexapose/imu/gravity.hpp"
#include "hexapose/kinematics/inverse.hpp"
#include "spectrum.hpp"

using namespace hexapose;
using namespace hexapose::sim;

namespace {
HexapodScenario move100mm() {
  HexapodScenario s;
  TcpMove m;
  m.position = s.geometry.T_b_p_home.act(s.geometry.p_p_tcp) + Vec3(0.1, 0.0, 0.0);
  m.profile = {ProfileShape::JerkLimited, 1.0, 0.25, 3.0, 60.0};
  m.dwell = 0.8;
  s.moves.push_back(m);
  s.zero_input_duration = 10.0;
  return s;
}
double maxPoseError(const std::vector<Pose>& a, const std::vector<Pose>& b, double* rot) {
  double pos = 0.0;
  *rot = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    const Vec6 e = poseError(a[i], b[i]);
    pos = std::max(pos, e.head<3>().norm());
    *rot = std::max(*rot, e.tail<3>().norm());
  }
  return pos;
}
}  // namespace

TEST(HexapodPlant, AtRestStaysAtTheCommandedPose) {
  HexapodScenario s;  // no moves
  s.rest_before = 1.0;
  s.encoder.backlash = 5e-6;
  ASSERT_TRUE(s.isValid(nullptr));
  const HexapodRunResult r = runHexapod(s, 1);
  ASSERT_TRUE(r.summary.ok()) << r.summary.message;
  ASSERT_EQ(r.t.size(), 1001u);
  double rot = 0.0;
  EXPECT_LT(maxPoseError(r.T_b_p_commanded, r.T_b_p, &rot), 1e-9);
  EXPECT_LT(rot, 1e-9);
  const StrutLengths home = inverseKinematics(s.geometry, s.geometry.T_b_p_home);
  for (size_t i = 0; i < r.t.size(); ++i) {
    EXPECT_LE((r.encoders[i] - home).cwiseAbs().maxCoeff(), 0.5e-6 + 1e-12);  // one quantisation step
  }
  // The ideal IMU at rest reads minus gravity in i.
  const Vec3 f_expected = (s.geometry.T_b_p_home.R * s.geometry.T_p_i.R).transpose() * (-r.g_b);
  EXPECT_LT((r.imu.back().f_i - f_expected).norm(), 1e-7);
  EXPECT_LT(r.imu.back().w_i.norm(), 1e-9);
}

TEST(HexapodPlant, DominantStructuralModeIsTheConfiguredOne) {
  HexapodScenario s;
  s.rest_before = 1.0;
  s.damping_ratio = 0.01;
  Vec6 f;
  Mat66 shapes;
  structuralModes(s, &f, &shapes);
  EXPECT_NEAR(f[0], s.mode_hz, 1e-9);  // by construction of the stiffness
  // Ring down from a small displacement along the lowest mode shape; FFT of the response.
  s.initial_perturbation = 1e-4 * shapes.col(0) / shapes.col(0).norm();
  const HexapodRunResult r = runHexapod(s, 1);
  ASSERT_TRUE(r.summary.ok()) << r.summary.message;
  int axis = 0;
  shapes.col(0).cwiseAbs().maxCoeff(&axis);
  std::vector<double> x;
  for (size_t i = 0; i < r.t.size(); ++i) x.push_back(poseError(r.T_b_p_commanded[i], r.T_b_p[i])[axis]);
  EXPECT_NEAR(dominantFrequency(x, s.sample_rate_hz, 5.0, 300.0, 0.1), s.mode_hz, 0.05 * s.mode_hz);
}

TEST(HexapodPlant, HalvingTheTolerancesChangesTheTrajectoryLittle) {
  // Stated bound: halving both CVODE tolerances (rtol 1e-8 or the shipped 1e-7, atol =
  // rtol / 100) moves the platform trajectory by less than 10 nm and 10 nrad anywhere, and the
  // IMU by < 1e-4 m/s^2 (measured at 1e-8: about 0.2 nm, 0.1 nrad and 1e-5 m/s^2), for both
  // integration methods.
  for (const double rtol : {1e-8, 1e-7})
    for (const IntegratorMethod method : {IntegratorMethod::Bdf, IntegratorMethod::Adams}) {
      HexapodScenario a = move100mm();
      a.integrator.method = method;
      a.integrator.relative_tolerance = rtol;
      a.integrator.absolute_tolerance = rtol / 100.0;
      HexapodScenario b = a;
      b.integrator.relative_tolerance *= 0.5;
      b.integrator.absolute_tolerance *= 0.5;
      const HexapodRunResult ra = runHexapod(a, 1), rb = runHexapod(b, 1);
      ASSERT_TRUE(ra.summary.ok() && rb.summary.ok());
      double rot = 0.0;
      EXPECT_LT(maxPoseError(ra.T_b_p, rb.T_b_p, &rot), 1e-8) << "rtol " << rtol;
      EXPECT_LT(rot, 1e-8) << "rtol " << rtol;
      double df = 0.0;
      for (size_t i = 0; i < ra.t.size(); ++i) df = std::max(df, (ra.imu_exact[i].f_i - rb.imu_exact[i].f_i).norm());
      EXPECT_LT(df, 1e-4);
    }
}

TEST(HexapodPlant, TcpMoveArrivesAndIdealImuIsExact) {
  const HexapodScenario s = move100mm();
  ASSERT_TRUE(s.isValid(nullptr));
  const HexapodRunResult r = runHexapod(s, 1);
  ASSERT_TRUE(r.summary.ok()) << r.summary.message;
  const Vec3 target = s.moves[0].position;
  EXPECT_LT((r.T_b_tcp.back().p - target).norm(), 2e-6);
  for (size_t i = 0; i < r.t.size(); ++i) {
    ASSERT_EQ(r.imu[i].f_i, r.imu_exact[i].f_i);
    ASSERT_EQ(r.imu[i].w_i, r.imu_exact[i].w_i);
  }
  // The struts flex during the move: truth departs from the command by more than the encoders do.
  double dev_truth = 0.0, dev_enc = 0.0;
  for (size_t i = 0; i < r.t.size(); ++i) {
    dev_truth = std::max(dev_truth, (r.lengths[i] - r.commanded[i]).cwiseAbs().maxCoeff());
    dev_enc = std::max(dev_enc, (r.encoders[i] - r.commanded[i]).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(dev_truth, 1e-6);
  EXPECT_GT(dev_truth, dev_enc * 0.5);
}

TEST(HexapodPlant, MoveOutsideTheStrokeIsInvalid) {
  HexapodScenario s = move100mm();
  s.moves[0].position.x() += 1.0;
  std::string why;
  EXPECT_FALSE(s.isValid(&why));
  EXPECT_NE(why.find("stroke"), std::string::npos) << why;
}

// A process force on the tool (HexapodScenario::tool_force): quasi-static at 1 Hz (mode 40
// Hz) it deflects the platform by the struts' static compliance, (J^T K J)^-1 [F; p_tcp x F],
// while the motor-side encoders, which follow the servo, do not move. Off, the run is the
// plant without it, bit for bit.
TEST(HexapodPlant, AToolForceDeflectsThePlatformByTheStrutComplianceAndNotTheEncoders) {
  HexapodScenario s;  // no moves, no gravity-sag change over time: at rest
  s.rest_before = 1.5;
  s.zero_input_duration = 10.0;
  const HexapodRunResult at_rest = runHexapod(s, 1);
  ASSERT_TRUE(at_rest.summary.ok()) << at_rest.summary.message;
  s.tool_force.push_back({1.0, Vec3(150.0, 0.0, 200.0)});
  ASSERT_TRUE(s.isValid(nullptr));
  const HexapodRunResult r = runHexapod(s, 1);
  ASSERT_TRUE(r.summary.ok()) << r.summary.message;
  // sin(2 pi t) = +1 at t = 0.25 s + n, -1 at t = 0.75 s + n: the peak-to-peak deflection
  const size_t up = 1250, down = 750;  // t = 1.25 s and 0.75 s (1 kHz)
  ASSERT_NEAR(r.t[up], 1.25, 1e-12);
  Vec6 stiffness;
  trueStrutProperties(s, &stiffness, nullptr);
  Mat66 J;
  inverseKinematics(s.geometry, r.T_b_p_commanded[up], nullptr, &J);
  const Mat3 R = r.T_b_p_commanded[up].R;
  Vec6 wrench;
  wrench << R.transpose() * Vec3(300.0, 0.0, 400.0), s.geometry.p_p_tcp.cross(R.transpose() * Vec3(300.0, 0.0, 400.0));
  const Mat66 K = J.transpose() * stiffness.asDiagonal() * J;
  const Vec6 xi_expected = K.ldlt().solve(wrench);  // peak to peak, right perturbation of p
  const Vec6 xi = poseError(r.T_b_p[down], r.T_b_p[up]);
  EXPECT_GT(xi_expected.head<3>().norm(), 1e-6) << "a force the test can see";
  EXPECT_LT((xi - xi_expected).head<3>().norm(), 0.02 * xi_expected.head<3>().norm())
      << xi.transpose() << " against " << xi_expected.transpose();
  EXPECT_LT((xi - xi_expected).tail<3>().norm(), 0.02 * xi_expected.tail<3>().norm());
  EXPECT_LE((r.encoders[up] - r.encoders[down]).cwiseAbs().maxCoeff(), 1e-6 + 1e-12);  // a count at most
  // Without it: the same plant bit for bit (the only change is the added wrench).
  HexapodScenario off = s;
  off.tool_force.clear();
  const HexapodRunResult again = runHexapod(off, 1);
  for (size_t i = 0; i < at_rest.t.size(); ++i) ASSERT_EQ(again.T_b_p[i].p, at_rest.T_b_p[i].p);
}
