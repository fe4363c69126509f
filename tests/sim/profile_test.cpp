#include "hexapose/sim/profile.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace hexapose::sim;

TEST(Profile, JerkLimitedRespectsLimitsAndArrives) {
  for (double distance : {0.001, 0.02, 0.1, 0.5}) {
    const ProfileSpec spec{ProfileShape::JerkLimited, 1.0, 0.4, 10.0, 250.0};
    const Profile p(distance, spec);
    ASSERT_GT(p.duration(), 0.0);
    ProfileState prev = p.at(0.0);
    const double dt = 1e-5;
    for (double t = dt; t <= p.duration() + 0.01; t += dt) {
      const ProfileState s = p.at(t);
      EXPECT_LE(std::abs(s.v), spec.v_max * (1 + 1e-9));
      EXPECT_LE(std::abs(s.a), spec.a_max * (1 + 1e-9));
      EXPECT_LE(std::abs(s.a - prev.a) / dt, spec.j_max * (1 + 1e-6));  // continuous acceleration
      EXPECT_NEAR(s.x - prev.x, 0.5 * (s.v + prev.v) * dt, 1e-9);       // x' = v
      prev = s;
    }
    const ProfileState end = p.at(p.duration() - 1e-9);
    EXPECT_NEAR(end.x, distance, 1e-9);
    EXPECT_NEAR(end.v, 0.0, 1e-6);
    EXPECT_NEAR(end.a, 0.0, 1e-6);
  }
}

TEST(Profile, QuinticIsMinimumJerkRestToRest) {
  const Profile p(0.1, {ProfileShape::Quintic, 2.0});
  EXPECT_DOUBLE_EQ(p.duration(), 2.0);
  EXPECT_NEAR(p.at(1.0).x, 0.05, 1e-15);
  EXPECT_NEAR(p.at(1.0).v, 1.875 * 0.1 / 2.0, 1e-15);
  EXPECT_NEAR(p.at(2.0).x, 0.1, 1e-15);
  EXPECT_EQ(p.at(-1.0).x, 0.0);
  EXPECT_EQ(p.at(3.0).v, 0.0);
}
