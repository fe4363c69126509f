#include "hexapose/kinematics/inverse.hpp"

#include <gtest/gtest.h>

#include <random>

#include "numeric_jacobian.hpp"
#include "workspace_sampler.hpp"

namespace hexapose {
namespace {

TEST(InverseKinematics, HomeLengthsMatchTheGeometryByHand) {
  const Geometry g = defaultMachineToolGeometry();
  const StrutLengths l = inverseKinematics(g, g.T_b_p_home);
  for (int k = 0; k < 6; ++k) {
    const Vec3 s = g.T_b_p_home.p + g.P_p.col(k) - g.B_b.col(k);
    EXPECT_NEAR(l[k], std::sqrt(s.x() * s.x() + s.y() * s.y() + s.z() * s.z()), 1e-15);
  }
  // symmetric machine: all six struts equal at home
  EXPECT_NEAR(l.maxCoeff() - l.minCoeff(), 0.0, 1e-12);
}

TEST(InverseKinematics, JacobianMatchesCentralDifferencesOverTheWorkspace) {
  const Geometry g = defaultMachineToolGeometry();
  std::mt19937_64 rng(11);
  for (int i = 0; i < 200; ++i) {
    const Pose T = test::samplePose(g, rng, 0.1, 0.26);
    Mat66 J;
    StrutDirections n;
    const StrutLengths l = inverseKinematics(g, T, &n, &J);
    const auto f = [&](const Vec6& xi) -> Vec6 { return inverseKinematics(g, retract(T, xi)); };
    const Mat66 Jn = test::numericJacobian<6, 6>(f, Vec6::Zero(), 1e-6);
    EXPECT_LT((J - Jn).cwiseAbs().maxCoeff(), 1e-8) << "pose " << i;
    for (int k = 0; k < 6; ++k) {
      EXPECT_NEAR(n.col(k).norm(), 1.0, 1e-15);
      EXPECT_LT((T.act(g.P_p.col(k)) - g.B_b.col(k) - l[k] * n.col(k)).norm(), 1e-15);
    }
  }
}

TEST(InverseKinematics, StrokeViolationsNameTheStruts) {
  Geometry g = defaultMachineToolGeometry();
  StrutLengths l = StrutLengths::Constant(0.8);
  EXPECT_EQ(strokeViolations(g, l), 0u);
  l[1] = 0.5;
  l[4] = 1.2;
  EXPECT_EQ(strokeViolations(g, l), (1u << 1) | (1u << 4));
  l[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(strokeViolations(g, l) & 1u);
}

}  // namespace
}  // namespace hexapose
