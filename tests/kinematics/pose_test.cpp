#include "hexapose/kinematics/pose.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace hexapose {
namespace {

TEST(Pose, ExpLogRoundTripOverAllAngles) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    Vec3 axis(u(rng), u(rng), u(rng));
    axis.normalize();
    // angles from 1e-12 rad to just below pi, where Log is hardest
    const double angle = (i % 4 == 0)   ? 1e-12 * (1 + i)
                         : (i % 4 == 1) ? std::numbers::pi - 1e-7 * (1 + i % 50)
                                        : std::abs(u(rng)) * 3.0;
    const Vec3 phi = angle * axis;
    const Mat3 R = expSO3(phi);
    EXPECT_NEAR((R.transpose() * R - Mat3::Identity()).norm(), 0.0, 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
    EXPECT_LT((logSO3(R) - phi).norm(), 1e-9 + 1e-12 * angle) << "angle " << angle;
  }
}

TEST(Pose, ExpMatchesEigenAngleAxis) {
  const Vec3 phi(0.3, -0.2, 0.9);
  const Mat3 expected = Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix();
  EXPECT_LT((expSO3(phi) - expected).norm(), 1e-15);
}

TEST(Pose, RpyIsZYXAndRoundTrips) {
  const Vec3 rpy(0.1, -0.4, 2.0);
  const Mat3 R = rotationFromRpy(rpy);
  const Mat3 expected = (Eigen::AngleAxisd(2.0, Vec3::UnitZ()) * Eigen::AngleAxisd(-0.4, Vec3::UnitY()) *
                         Eigen::AngleAxisd(0.1, Vec3::UnitX()))
                            .toRotationMatrix();
  EXPECT_LT((R - expected).norm(), 1e-15);
  EXPECT_LT((rpyFromRotation(R) - rpy).norm(), 1e-14);
}

TEST(Pose, ComposeWithInverseIsIdentity) {
  const Pose T = Pose::fromRpy(Vec3(0.2, 0.1, -0.7), Vec3(0.1, -0.3, 0.8));
  const Pose I = T * T.inverse();
  EXPECT_LT((I.R - Mat3::Identity()).norm(), 1e-15);
  EXPECT_LT(I.p.norm(), 1e-15);
  const Vec3 x(0.3, 0.2, -0.1);
  EXPECT_LT((T.inverse().act(T.act(x)) - x).norm(), 1e-15);
}

TEST(Pose, RetractAndPoseErrorAreInverse) {
  const Pose T_ref = Pose::fromRpy(Vec3(0.2, 0.1, -0.7), Vec3(0.1, -0.3, 0.8));
  Vec6 xi;
  xi << 0.01, -0.02, 0.03, 0.1, -0.05, 0.2;
  const Pose T = retract(T_ref, xi);
  EXPECT_LT((poseError(T_ref, T) - xi).norm(), 1e-14);
  // right perturbation: the position offset is expressed in the reference frame
  EXPECT_LT((T.p - (T_ref.p + T_ref.R * xi.head<3>())).norm(), 1e-15);
}

TEST(Pose, QuaternionIsHamiltonChildToParent) {
  // q_b_p for a 90 deg yaw maps x_p = (1, 0, 0) to x_b = (0, 1, 0)
  const Pose T = Pose::fromRpy(Vec3(0, 0, std::numbers::pi / 2), Vec3::Zero());
  const Eigen::Quaterniond q = T.quaternion();
  EXPECT_NEAR(q.w(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(q.z(), std::sqrt(0.5), 1e-15);
  EXPECT_LT((q * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-15);
}

}  // namespace
}  // namespace hexapose
