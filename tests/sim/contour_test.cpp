// The continuous circular contour (issue 10): commanded trajectory and the shipped scenario.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/kinematics/inverse.hpp"
#include "hexapose/sim/hexapod.hpp"

using namespace hexapose;
using namespace hexapose::sim;

namespace {
const std::string kSource = HEXAPOSE_SOURCE_DIR;
}

TEST(Contour, ShippedContourStaysOnItsCircleAndNeverStops) {
  const io::ScenarioConfig c = io::loadScenario(kSource + "/config/scenarios/hexapod-contour.yaml");
  ASSERT_TRUE(c.hexapod);
  const HexapodScenario& s = *c.hexapod;
  ASSERT_EQ(s.moves.size(), 1u);
  const CircleSpec& circle = s.moves[0].circle;
  EXPECT_EQ(s.moves[0].kind, MoveKind::Circle);
  EXPECT_EQ(circle.radius, 0.05);
  EXPECT_EQ(circle.speed, 0.1);
  EXPECT_NEAR(circle.tilt_amplitude, 2.0 * std::numbers::pi / 180.0, 1e-15);
  const CommandedTrajectory traj(s);
  EXPECT_NEAR(traj.duration(), s.rest_before + 60.0, 1e-12);
  const Vec3 start = s.geometry.T_b_p_home.act(s.geometry.p_p_tcp);
  const Vec3 centre = start - circle.radius * Vec3::UnitX();
  double max_radial = 0.0, max_z = 0.0, max_speed_error = 0.0, max_tilt = 0.0, max_twist_error = 0.0;
  double min_speed = 1e9;
  const double t_steady = s.rest_before + circle.ramp, h = 1e-6;
  for (double t = 0.0; t <= traj.duration(); t += 1e-3) {
    Vec6 xi_dot;
    const Pose T = traj.platformPose(t, &xi_dot);
    const Vec3 p_tcp = T.act(s.geometry.p_p_tcp);
    max_radial = std::max(max_radial, std::abs((p_tcp - centre).head<2>().norm() - circle.radius));
    max_z = std::max(max_z, std::abs(p_tcp.z() - centre.z()));
    max_tilt = std::max(max_tilt, logSO3(s.geometry.T_b_p_home.R.transpose() * T.R).norm());
    // TCP speed from the twist: v_tcp = R (v_p + w x p_p_tcp) in b.
    const Vec3 v_tcp = T.R * (xi_dot.head<3>() + xi_dot.tail<3>().cross(s.geometry.p_p_tcp));
    if (t >= t_steady) max_speed_error = std::max(max_speed_error, std::abs(v_tcp.norm() - circle.speed));
    if (t > s.rest_before + 0.5) min_speed = std::min(min_speed, v_tcp.norm());
    // The commanded twist is the pose's derivative (central difference, right perturbation).
    if (t > h && t + h < traj.duration()) {
      const Pose Tm = traj.platformPose(t - h), Tp = traj.platformPose(t + h);
      Vec6 fd;
      fd << Tm.R.transpose() * (Tp.p - Tm.p) / (2.0 * h), logSO3(Tm.R.transpose() * Tp.R) / (2.0 * h);
      max_twist_error = std::max(max_twist_error, (fd - xi_dot).norm());
    }
  }
  EXPECT_LT(max_radial, 1e-12);
  EXPECT_LT(max_z, 1e-12);
  EXPECT_LT(max_speed_error, 1e-12);
  EXPECT_GT(min_speed, 1e-2);  // never stops once started (h(1/4) = 0.10 of the speed)
  EXPECT_NEAR(max_tilt, circle.tilt_amplitude, 1e-4);
  EXPECT_LT(max_twist_error, 1e-6);
  // The struts stay in their stroke and the plant runs it (a short piece of it here).
  std::string why;
  EXPECT_TRUE(s.isValid(&why)) << why;
  HexapodScenario piece = s;
  piece.moves[0].circle.duration = 3.0;
  const HexapodRunResult r = runHexapod(piece, 1);
  ASSERT_TRUE(r.summary.ok()) << r.summary.message;
  EXPECT_LT(poseError(r.T_b_p_commanded.back(), r.T_b_p.back()).head<3>().norm(), 1e-4);
}

TEST(Contour, ACircleMustBeTheLastMove) {
  HexapodScenario s;
  TcpMove c;
  c.kind = MoveKind::Circle;
  c.circle.duration = 2.0;
  TcpMove p;
  p.position = s.geometry.T_b_p_home.act(s.geometry.p_p_tcp);
  s.moves = {c, p};
  std::string why;
  EXPECT_FALSE(s.isValid(&why));
  EXPECT_NE(why.find("last move"), std::string::npos) << why;
  s.moves = {c};
  EXPECT_TRUE(s.isValid(&why)) << why;
  s.moves[0].circle.radius = 0.5;  // 1 m across: out of the stroke
  s.moves[0].circle.duration = 40.0;
  EXPECT_FALSE(s.isValid(&why));
  EXPECT_NE(why.find("stroke"), std::string::npos) << why;
}
