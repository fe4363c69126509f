#include "hexapose/kinematics/assembly_modes.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "hexapose/io/geometry_yaml.hpp"
#include "hexapose/kinematics/inverse.hpp"

namespace hexapose {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

bool contains(const AssemblyModes& r, const Pose& T, double tol = 1e-7) {
  for (const auto& m : r.modes) {
    const Vec6 xi = poseError(T, m.T_b_p);
    if (xi.head<3>().norm() < tol && xi.tail<3>().norm() < tol) return true;
  }
  return false;
}

// A geometry with four known assembly modes: platform joints P_k chosen freely (not coplanar),
// then each base joint B_k is the centre of the sphere through the four points T_i P_k, so
// strut k has the same length in all four poses T_1..T_4.
struct Constructed {
  Geometry geometry;
  std::vector<Pose> poses;
  StrutLengths lengths;
};

Constructed constructFourModes() {
  Constructed c;
  c.poses = {Pose::fromRpy(Vec3(2, -3, 5) * kDeg, Vec3(0.02, -0.01, 0.80)),
             Pose::fromRpy(Vec3(35, 10, -20) * kDeg, Vec3(-0.10, 0.15, 0.70)),
             Pose::fromRpy(Vec3(-25, 30, 40) * kDeg, Vec3(0.12, 0.05, 0.95)),
             Pose::fromRpy(Vec3(10, -35, -50) * kDeg, Vec3(-0.05, -0.12, 0.60))};
  Geometry& g = c.geometry;
  g.name = "constructed-four-modes";
  const double angles[6] = {10, 70, 130, 190, 250, 310};
  const double radii[6] = {0.30, 0.25, 0.32, 0.27, 0.29, 0.24};
  const double heights[6] = {0.03, -0.02, 0.05, 0.0, -0.04, 0.02};
  for (int k = 0; k < 6; ++k) {
    g.P_p.col(k) = Vec3(radii[k] * std::cos(angles[k] * kDeg), radii[k] * std::sin(angles[k] * kDeg), heights[k]);
    Vec3 x[4];
    for (int i = 0; i < 4; ++i) x[i] = c.poses[i].act(g.P_p.col(k));
    // |B - x_i|^2 equal for all i:  2 (x_i - x_0) . B = |x_i|^2 - |x_0|^2,  i = 1..3
    Mat3 A;
    Vec3 b;
    for (int i = 1; i < 4; ++i) {
      A.row(i - 1) = 2.0 * (x[i] - x[0]).transpose();
      b[i - 1] = x[i].squaredNorm() - x[0].squaredNorm();
    }
    g.B_b.col(k) = A.fullPivLu().solve(b);
  }
  g.T_b_p_home = c.poses[0];
  c.lengths = inverseKinematics(g, c.poses[0]);
  g.strut_min = 0.5 * c.lengths.minCoeff();
  g.strut_max = 2.0 * c.lengths.maxCoeff();
  return c;
}

TEST(AssemblyModes, ConstructedGeometryHasItsFourKnownModes) {
  const Constructed c = constructFourModes();
  for (const Pose& T : c.poses) {
    ASSERT_LT((inverseKinematics(c.geometry, T) - c.lengths).cwiseAbs().maxCoeff(), 1e-12) << "construction";
  }
  const AssemblyModes r = allAssemblyModes(c.geometry, c.lengths);
  ASSERT_GE(r.modes.size(), 4u);
  for (size_t i = 0; i < c.poses.size(); ++i) EXPECT_TRUE(contains(r, c.poses[i])) << "pose " << i;
  // Nearest-to-home first, and home is pose 0.
  EXPECT_TRUE(contains(AssemblyModes{{r.modes.front()}, 0, 0, 0}, c.poses[0]));
}

TEST(AssemblyModes, EveryModeFitsTheLengthsAndIsDistinct) {
  const Constructed c = constructFourModes();
  const AssemblyModes r = allAssemblyModes(c.geometry, c.lengths);
  for (size_t i = 0; i < r.modes.size(); ++i) {
    const auto& m = r.modes[i];
    EXPECT_LT((inverseKinematics(c.geometry, m.T_b_p) - c.lengths).cwiseAbs().maxCoeff(), 1e-11);
    EXPECT_GE(m.singular_value_ratio, 0.0);
    EXPECT_LE(m.singular_value_ratio, 1.0);
    for (size_t j = 0; j < i; ++j) {
      const Vec6 xi = poseError(r.modes[j].T_b_p, m.T_b_p);
      EXPECT_TRUE(xi.head<3>().norm() > 1e-6 || xi.tail<3>().norm() > 1e-6) << i << " duplicates " << j;
    }
  }
}

TEST(AssemblyModes, PlanarMachineToolHasTheMirrorOfHome) {
  // Base and platform joints both lie in z = 0, so reflecting a solution in the base plane
  // (p -> S p, R -> S R S, S = diag(1, 1, -1)) gives another one.
  const Geometry g = defaultMachineToolGeometry();
  const Pose home = Pose::fromRpy(Vec3(3, -4, 6) * kDeg, Vec3(0.02, -0.03, 0.82));
  const Mat3 S = Vec3(1, 1, -1).asDiagonal();
  const Pose mirror{S * home.R * S, S * home.p};
  const StrutLengths l = inverseKinematics(g, home);
  ASSERT_LT((inverseKinematics(g, mirror) - l).cwiseAbs().maxCoeff(), 1e-12);
  const AssemblyModes r = allAssemblyModes(g, l);
  EXPECT_TRUE(contains(r, home));
  EXPECT_TRUE(contains(r, mirror));
  EXPECT_EQ(r.modes.size() % 2, 0u) << "modes come in mirror pairs";
}

TEST(AssemblyModes, ShippedGeneralGeometryFindsHomeDeterministically) {
  const Geometry g = io::loadGeometry(HEXAPOSE_SOURCE_DIR "/config/hexapods/general.yaml");
  const StrutLengths l = inverseKinematics(g, g.T_b_p_home);
  const AssemblyModes a = allAssemblyModes(g, l);
  const AssemblyModes b = allAssemblyModes(g, l);
  EXPECT_TRUE(contains(a, g.T_b_p_home));
  ASSERT_EQ(a.modes.size(), b.modes.size());
  for (size_t i = 0; i < a.modes.size(); ++i) EXPECT_TRUE(contains(b, a.modes[i].T_b_p));
  EXPECT_LE(a.modes.size(), 40u);
  EXPECT_LT(a.last_new_start, a.starts / 2) << "the last mode appeared late: raise the default starts";
}

TEST(AssemblyModes, InconsistentLengthsGiveNoMode) {
  const Geometry g = defaultMachineToolGeometry();
  StrutLengths l = StrutLengths::Constant(0.85);
  l[0] = 0.1;  // joints 1 and 2 are ~0.17 m apart on the base and ~0.39 m on the platform:
  l[1] = 2.0;  // no pose makes struts 1 and 2 differ by 1.9 m
  const AssemblyModes r = allAssemblyModes(g, l);
  EXPECT_TRUE(r.modes.empty());
  EXPECT_EQ(r.converged_starts, 0);
}

TEST(AssemblyModes, OptionsAreChecked) {
  AssemblyModeOptions o;
  std::string why;
  EXPECT_TRUE(o.isValid(&why));
  o.starts = 0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("starts"), std::string::npos);
}

}  // namespace
}  // namespace hexapose
