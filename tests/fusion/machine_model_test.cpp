// The machine model's flex sensitivities (machine_model.hpp) against central differences.
#include <gtest/gtest.h>

#include "hexapose/fusion/machine_model.hpp"
#include "hexapose/kinematics/pose.hpp"

namespace hexapose {
namespace {

/// A test model and a well-conditioned J (not symmetric, near identity).
fusion::StrutFlexModel testModel(Mat66* J) {
  fusion::StrutFlexModel model;
  model.mass_over_stiffness << 1e-7, 1.2e-7, 0.9e-7, 1.1e-7, 1e-7, 1.3e-7;
  model.inertia_over_mass << 0.01, 0.012, 0.02;
  model.p_p_cg << 0.01, -0.02, 0.05;
  J->setIdentity();
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) (*J)(i, j) += 0.1 * std::sin(1.0 + 3 * i + j);
  }
  return model;
}

/// The 6 x 3 Jacobian against central differences of flexAt(x) about x0 (step 1e-4).
template <typename FlexAt>
void expectCentralDifferences(const Eigen::Matrix<double, 6, 3>& jacobian, const FlexAt& flexAt, const Vec3& x0) {
  const double h = 1e-4;
  for (int j = 0; j < 3; ++j) {
    const Vec3 e = Vec3::Unit(j) * h;
    const StrutLengths numeric = (flexAt(x0 + e) - flexAt(x0 - e)) / (2.0 * h);
    for (int k = 0; k < 6; ++k) {
      EXPECT_NEAR(jacobian(k, j), numeric[k], 1e-6 * numeric.cwiseAbs().maxCoeff()) << "strut " << k << " axis " << j;
    }
    EXPECT_GT(numeric.cwiseAbs().maxCoeff(), 0.0);
  }
}

// d flex / d p_p_cg (the consider analysis's CoM column, pose_corrector.cpp): the CoM moves the
// load's lever arm from the IMU and the moment arm of the force, both in strutFlexCgJacobian.
TEST(MachineModel, StrutFlexCgJacobianMatchesCentralDifferences) {
  Mat66 J;
  const fusion::StrutFlexModel model = testModel(&J);
  const Vec3 f_p(0.3, -0.2, 9.9), w_p(0.2, -0.1, 0.4), dw_p(1.5, 2.0, -0.7), p_p_imu(0.05, 0.02, -0.03);
  const auto flexAt = [&](const Vec3& p_p_cg) {
    fusion::StrutFlexModel m = model;
    m.p_p_cg = p_p_cg;
    StrutLengths flex;
    EXPECT_TRUE(fusion::strutFlex(m, J, fusion::platformLoadFromImu(f_p, w_p, dw_p, p_p_imu, p_p_cg), &flex));
    return flex;
  };
  Eigen::Matrix<double, 6, 3> d_flex_d_cg;
  ASSERT_TRUE(fusion::strutFlexCgJacobian(model, J, fusion::platformLoadFromImu(f_p, w_p, dw_p, p_p_imu, model.p_p_cg),
                                          &d_flex_d_cg));
  expectCentralDifferences(d_flex_d_cg, flexAt, model.p_p_cg);
}

// d flex / d inertia_over_mass (the consider analysis's inertia columns, pose_corrector.cpp):
// the platform's angular acceleration and its gyroscopic moment, strutFlexInertiaJacobian.
TEST(MachineModel, StrutFlexInertiaJacobianMatchesCentralDifferences) {
  Mat66 J;
  const fusion::StrutFlexModel model = testModel(&J);
  const fusion::PlatformLoad load = fusion::platformLoadFromImu(
      Vec3(0.3, -0.2, 9.9), Vec3(0.2, -0.1, 0.4), Vec3(1.5, 2.0, -0.7), Vec3(0.05, 0.02, -0.03), model.p_p_cg);
  const auto flexAt = [&](const Vec3& inertia_over_mass) {
    fusion::StrutFlexModel m = model;
    m.inertia_over_mass = inertia_over_mass;
    StrutLengths flex;
    EXPECT_TRUE(fusion::strutFlex(m, J, load, &flex));
    return flex;
  };
  Eigen::Matrix<double, 6, 3> d_flex_d_inertia;
  ASSERT_TRUE(fusion::strutFlexInertiaJacobian(model, J, load, &d_flex_d_inertia));
  expectCentralDifferences(d_flex_d_inertia, flexAt, model.inertia_over_mass);
}

// A force on the tool is the inertial load of a platform whose CoM sits at the TCP, over the
// mass: strutFlexToolForceJacobian equals strutFlex of f = R^T F / m at p_cg = p_tcp, and no
// mass is an error, not an Inf.
TEST(MachineModel, StrutFlexToolForceJacobianIsTheFlexOfThatForceAtTheTcp) {
  fusion::StrutFlexModel model;
  model.mass_over_stiffness << 4e-6, 4.4e-6, 3.8e-6, 4.1e-6, 4.6e-6, 3.9e-6;
  model.inertia_over_mass << 0.03, 0.03, 0.058;
  model.p_p_cg << 0.02, -0.03, 0.04;
  Mat66 J = Mat66::Identity();
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) J(i, j) += 0.1 * std::sin(2.0 + 5 * i + j);
  }
  const Mat3 R_b_p = expSO3(Vec3(0.02, -0.01, 0.3));
  const Vec3 p_p_tcp(0.01, 0.0, -0.25), F_b(30.0, -12.0, 45.0);
  const double mass = 60.0;
  Eigen::Matrix<double, 6, 3> d_flex_d_force;
  ASSERT_TRUE(fusion::strutFlexToolForceJacobian(model, J, R_b_p, p_p_tcp, mass, &d_flex_d_force));
  fusion::StrutFlexModel at_tcp = model;
  at_tcp.p_p_cg = p_p_tcp;
  fusion::PlatformLoad load;
  load.f_p_cg = R_b_p.transpose() * F_b / mass;
  StrutLengths flex;
  ASSERT_TRUE(fusion::strutFlex(at_tcp, J, load, &flex));
  const StrutLengths linear = d_flex_d_force * F_b;
  EXPECT_GT(flex.cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((linear - flex).cwiseAbs().maxCoeff(), 1e-12 * flex.cwiseAbs().maxCoeff() + 1e-20);
  EXPECT_FALSE(fusion::strutFlexToolForceJacobian(model, J, R_b_p, p_p_tcp, 0.0, &d_flex_d_force));
  EXPECT_EQ(d_flex_d_force.cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
}  // namespace hexapose
