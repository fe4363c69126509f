// The commissioning excitation design (issue 9).
#include "hexapose/sim/excitation.hpp"

#include <gtest/gtest.h>

#include <set>

#include "hexapose/io/scenario_yaml.hpp"

using namespace hexapose;
using namespace hexapose::sim;

TEST(Excitation, SixAxesReversalsRestsAndLevelsInsideTheStroke) {
  const Geometry g = defaultMachineToolGeometry();
  ExcitationOptions o;
  o.duration = 59.0;
  const ExcitationResult r = designExcitation(g, o);
  ASSERT_TRUE(r.ok()) << r.why;
  const ExcitationStats& st = r.stats;
  for (int k = 0; k < 6; ++k) EXPECT_GE(st.strut_reversals[k], 20) << "strut " << k + 1;
  EXPECT_GE(st.rests, 3);
  EXPECT_GE(st.blocks, 3);
  for (int axis = 0; axis < 3; ++axis) EXPECT_GT(st.peak_twist[axis], 0.05) << axis;  // [m/s]
  for (int axis = 3; axis < 6; ++axis) EXPECT_GT(st.peak_twist[axis], 0.1) << axis;   // [rad/s]
  std::set<double> levels;
  for (const TcpMove& m : r.moves) {
    if (m.profile.shape == ProfileShape::JerkLimited) levels.insert(m.profile.a_max);
    EXPECT_LE(m.profile.j_max, o.j_max);
  }
  EXPECT_EQ(levels, std::set<double>(o.acceleration_levels.begin(), o.acceleration_levels.end()));
  // Independently of the stats: a scenario with these moves validates (stroke sampled every
  // 2 ms) and lasts exactly the duration after its rest.
  HexapodScenario s;
  s.geometry = g;
  s.rest_before = 1.0;
  s.moves = r.moves;
  std::string why;
  EXPECT_TRUE(s.isValid(&why)) << why;
  EXPECT_NEAR(s.duration(), 60.0, 1e-9);
  EXPECT_GE(st.min_strut_length, g.strut_min);
  EXPECT_LE(st.max_strut_length, g.strut_max);
  EXPECT_LE(st.peak_strut_speed, o.strut_speed_max);
  EXPECT_LE(st.peak_strut_acceleration, o.strut_acceleration_max);
}

TEST(Excitation, WhatCannotFitSaysWhy) {
  const Geometry g = defaultMachineToolGeometry();
  ExcitationOptions o;
  o.duration = 10.0;
  ExcitationResult r = designExcitation(g, o);
  EXPECT_EQ(r.status, ExcitationStatus::TooShort);
  EXPECT_NE(r.why.find("needs"), std::string::npos) << r.why;
  o.duration = 300.0;
  o.translation_amplitude = 0.4;
  r = designExcitation(g, o);
  EXPECT_EQ(r.status, ExcitationStatus::OutsideStroke) << r.why;
  EXPECT_NE(r.why.find("stroke"), std::string::npos) << r.why;
  o = {};
  o.strut_speed_max = 0.05;
  r = designExcitation(g, o);
  EXPECT_EQ(r.status, ExcitationStatus::ActuatorLimit) << r.why;
  o = {};
  o.min_reversals = 100000;
  r = designExcitation(g, o);
  EXPECT_EQ(r.status, ExcitationStatus::TooFewReversals) << r.why;
  EXPECT_NE(r.why.find("strut"), std::string::npos) << r.why;
  o = {};
  o.acceleration_levels = {};
  EXPECT_EQ(designExcitation(g, o).status, ExcitationStatus::InvalidOptions);
}

TEST(Excitation, PointToPointWithoutReversalsIsCounted) {
  // The statistics see a one-way move for what it is: no reversal, one rest.
  const Geometry g = defaultMachineToolGeometry();
  TcpMove m;
  m.position = g.T_b_p_home.act(g.p_p_tcp) + Vec3(0.05, 0.0, 0.0);
  m.profile = {ProfileShape::JerkLimited, 1.0, 0.2, 2.0, 50.0};
  m.dwell = 2.0;
  const ExcitationStats st = excitationStats(g, {m}, 1.5);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(st.strut_reversals[k], 0) << k;
  EXPECT_EQ(st.rests, 0);  // the dwell is away from home
  EXPECT_GT(st.peak_twist[0], 0.1);
  EXPECT_EQ(st.peak_twist[3], 0.0);
}

TEST(Excitation, ShippedCommissioningScenarioIsTheDesign) {
  const io::ScenarioConfig c = io::loadScenario(HEXAPOSE_SOURCE_DIR "/config/scenarios/commissioning.yaml");
  ASSERT_TRUE(c.hexapod);
  EXPECT_NEAR(c.hexapod->duration(), 60.0, 1e-6);
  EXPECT_FALSE(c.plant_path.empty());
  const ExcitationStats st = excitationStats(c.hexapod->geometry, c.hexapod->moves, 1.5);
  for (int k = 0; k < 6; ++k) EXPECT_GE(st.strut_reversals[k], 20) << k;
  EXPECT_GE(st.rests, 3);
  EXPECT_GT(st.peak_twist.minCoeff(), 0.05);
}
