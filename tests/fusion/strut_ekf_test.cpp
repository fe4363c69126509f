// The per-strut measurement model of the StrutEkf against finite differences.
#include "hexapose/fusion/strut_ekf.hpp"

#include <gtest/gtest.h>

#include "hexapose/kinematics/inverse.hpp"

namespace hexapose {
namespace {

TEST(StrutEkf, EncoderJacobianMatchesFiniteDifferences) {
  const Geometry g = defaultMachineToolGeometry();
  fusion::StrutFilterState x;
  const Pose T_b_p = retract(g.T_b_p_home, (Vec6() << 0.01, -0.02, 0.03, 0.02, -0.01, 0.03).finished());
  const Pose T_b_i = T_b_p * g.T_p_i;
  x.nav.R_b_i = T_b_i.R;
  x.nav.p_b_i = T_b_i.p;
  x.bias.b_a = Vec3(0.01, -0.02, 0.03);
  x.backlash << 1e-6, -2e-6, 0.5e-6, 0, 2e-6, -1e-6;
  x.compliance << 0.1, -0.1, 0.2, 0.0, -0.2, 0.05;
  // a load that depends on b_a linearly: flex = F0 + D (b_a0 - b_a), as the corrector builds it
  fusion::StrutLoadInput load;
  load.d_flex_d_accel_bias << 1, 2, 3, -1, 0, 2, 0.5, 0.5, 0.5, 2, -2, 1, 0, 1, 0, 3, 1, -1;
  load.d_flex_d_accel_bias *= 4e-6;
  load.flex << 30e-6, 32e-6, 28e-6, 31e-6, 29e-6, 30e-6;
  load.sag << 29e-6, 31e-6, 28e-6, 30e-6, 29e-6, 31e-6;
  const Vec3 b_a0 = x.bias.b_a;
  auto zOf = [&](const fusion::StrutFilterState& y) {
    fusion::StrutLoadInput l = load;
    l.flex += load.d_flex_d_accel_bias * (b_a0 - y.bias.b_a);  // (the sag is the command's)
    StrutLengths z;
    fusion::predictEncoders(g, y, l, &z, nullptr);
    return z;
  };
  StrutLengths z0;
  fusion::StrutJacobian H;
  fusion::predictEncoders(g, x, load, &z0, &H);
  EXPECT_LT((z0 - zOf(x)).norm(), 1e-15);
  const double h = 1e-7;
  fusion::StrutJacobian numeric;
  for (int i = 0; i < fusion::strut_ekf::kStates; ++i) {
    fusion::VecS dx = fusion::VecS::Zero();
    dx[i] = h;
    const StrutLengths zp = zOf(fusion::retract(x, dx));
    dx[i] = -h;
    const StrutLengths zm = zOf(fusion::retract(x, dx));
    numeric.col(i) = (zp - zm) / (2 * h);
  }
  for (int i = 0; i < fusion::strut_ekf::kStates; ++i) {
    EXPECT_LT((numeric.col(i) - H.col(i)).norm(), 1e-7 * std::max(1.0, H.col(i).norm())) << "state " << i;
  }
  // and a wrong Jacobian would be seen: the pose columns are not zero
  EXPECT_GT(H.middleCols<3>(fusion::strut_ekf::kPos).norm(), 0.5);
}

// With consider_compliance (and consider_backlash) the six updates are the Schmidt-Kalman
// filter's: the gain rows of the consider states are zero, P+ = (I - K h) P (I - K h)^T +
// K r K^T strut by strut, so their values and their own covariance block stay as they were
// while every cross covariance is corrected (the one-sided rank-one form would leave P_cx wrong).
void expectSchmidtUpdate(bool consider_compliance, bool consider_backlash) {
  using namespace fusion::strut_ekf;
  const Geometry g = defaultMachineToolGeometry();
  fusion::StrutFilterState x;
  const Pose T_b_i = g.T_b_p_home * g.T_p_i;
  x.nav.R_b_i = T_b_i.R;
  x.nav.p_b_i = T_b_i.p;
  x.compliance << 0.05, -0.02, 0.0, 0.1, -0.1, 0.03;
  x.backlash << 1e-6, -2e-6, 0.5e-6, 2.5e-6, -1e-6, 0.0;
  imu::ImuSample sample;
  sample.f_i = T_b_i.R.transpose() * Vec3(0.0, 0.0, 9.81);
  fusion::StrutEkfOptions options;
  options.consider_compliance = consider_compliance;
  options.consider_backlash = consider_backlash;
  fusion::StrutEkf ekf(options);
  ekf.reset(x, sample, Vec3::Constant(1e-2), Vec3::Constant(1e-5), StrutLengths::Constant(2e-6),
            StrutLengths::Constant(0.3), 1e-3);
  // one propagation, so that pose and biases are correlated
  imu::ImuSample next = sample;
  next.t = 1e-3;
  next.f_i += Vec3(0.5, -0.2, 0.1);
  next.w_i = Vec3(1e-3, -2e-3, 3e-3);
  ASSERT_EQ(ekf.propagate(next, Vec3(0.0, 0.0, -9.81)), fusion::EkfStatus::Ok);
  fusion::StrutLoadInput load;
  load.flex << 30e-6, 32e-6, 28e-6, 31e-6, 29e-6, 30e-6;
  load.sag << 20e-6, 21e-6, 19e-6, 22e-6, 20e-6, 21e-6;
  load.d_flex_d_accel_bias.setConstant(3e-6);
  load.reading_rate.setConstant(1e-3);
  const fusion::StrutFilterState before = ekf.x();
  fusion::MatS P = ekf.covariance();
  StrutLengths z_pred;
  fusion::StrutJacobian H;
  fusion::predictEncoders(g, before, load, &z_pred, &H);
  const StrutLengths variance = StrutLengths::Constant(1e-12);
  for (int k = 0; k < 6; ++k) {
    const fusion::RowS h = H.row(k);
    const double S = h * P * h.transpose() + variance[k];
    fusion::VecS K = P * h.transpose() / S;
    if (consider_compliance) K.segment<6>(kCompliance).setZero();
    if (consider_backlash) K.segment<6>(kBacklash).setZero();
    const fusion::MatS A = fusion::MatS::Identity() - K * h;
    P = A * P * A.transpose() + K * variance[k] * K.transpose();
  }
  const Eigen::Matrix<double, 6, 6> P_cc_before = ekf.covariance().block<6, 6>(kCompliance, kCompliance);
  const Eigen::Matrix<double, 6, 6> P_bb_before = ekf.covariance().block<6, 6>(kBacklash, kBacklash);
  StrutLengths z = z_pred + StrutLengths::Constant(0.5e-6), nis;
  ASSERT_EQ(ekf.updateStruts(g, z, variance, load, &nis), 6);
  const fusion::MatS& P_filter = ekf.covariance();
  EXPECT_LT((P_filter - P).cwiseAbs().maxCoeff(), 1e-9 * P.cwiseAbs().maxCoeff());
  if (consider_compliance) {
    EXPECT_EQ(ekf.x().compliance, before.compliance);
    EXPECT_TRUE((P_filter.block<6, 6>(kCompliance, kCompliance) == P_cc_before));
    // the cross covariances did change (the pose learnt something correlated with c)
    EXPECT_GT((P_filter.block<6, 6>(kTheta, kCompliance).cwiseAbs().maxCoeff()), 0.0);
  }
  if (consider_backlash) {
    EXPECT_EQ(ekf.x().backlash, before.backlash);
    EXPECT_TRUE((P_filter.block<6, 6>(kBacklash, kBacklash) == P_bb_before));
    EXPECT_GT((P_filter.block<6, 6>(kTheta, kBacklash).cwiseAbs().maxCoeff()), 0.0);
  } else {
    EXPECT_NE(ekf.x().backlash, before.backlash);  // the test can tell the two apart
  }
  // the pose moved
  EXPECT_GT((ekf.x().nav.p_b_i - before.nav.p_b_i).norm(), 0.0);
}

TEST(StrutEkf, ConsiderComplianceIsTheSchmidtUpdate) { expectSchmidtUpdate(true, false); }
TEST(StrutEkf, ConsiderBacklashIsTheSchmidtUpdate) { expectSchmidtUpdate(false, true); }
TEST(StrutEkf, ConsiderComplianceAndBacklashIsTheSchmidtUpdate) { expectSchmidtUpdate(true, true); }

// The IMU model's own error density adds to the accelerometer's in the velocity block only,
// as q dt per step; and a re-seed keeps the velocity it is given (a lock-out while the
// platform moves must not restart it at rest).
TEST(StrutEkf, ModelAccelerationNoiseAndReseedVelocity) {
  using namespace fusion::strut_ekf;
  fusion::StrutFilterState x;
  imu::ImuSample sample;
  sample.f_i = Vec3(0.0, 0.0, 9.81);
  fusion::StrutEkfOptions options;
  fusion::StrutEkf plain(options), with_model(options);
  for (fusion::StrutEkf* e : {&plain, &with_model}) {
    e->reset(x, sample, Vec3::Constant(1e-3), Vec3::Constant(1e-6), StrutLengths::Constant(1e-6), StrutLengths::Zero());
  }
  imu::ImuSample next = sample;
  next.t = 1e-3;
  const double q = 4e-7;  // [m^2/s^3]
  ASSERT_EQ(plain.propagate(next, Vec3(0.0, 0.0, -9.81)), fusion::EkfStatus::Ok);
  ASSERT_EQ(with_model.propagate(next, Vec3(0.0, 0.0, -9.81), 1.0, q), fusion::EkfStatus::Ok);
  fusion::MatS d = with_model.covariance() - plain.covariance();
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(d(kVel + k, kVel + k), q * 1e-3, 1e-6 * q * 1e-3);
  d.block<3, 3>(kVel, kVel).diagonal().setZero();
  EXPECT_LT(d.cwiseAbs().maxCoeff(), 1e-20);

  const Vec3 v(0.1, -0.05, 0.0);
  plain.reseedPose(Pose{}, 2e-3, next, 1e-5, 1e-5, 1e-2, v);
  EXPECT_EQ(plain.state().v_b_i, v);
  plain.reseedPose(Pose{}, 3e-3, next, 1e-5, 1e-5, 1e-2);
  EXPECT_EQ(plain.state().v_b_i, Vec3::Zero());
}

// At rest the pose and velocity are held (the IMU sample drives nothing), only the random walks
// grow the covariance; the pseudo-measurements take the velocity to zero, the gyro bias to the
// gyro's reading and the accelerometer bias to f - R^T (-g), without moving the attitude.
TEST(StrutEkf, StationaryHoldAndPseudoMeasurements) {
  using namespace fusion::strut_ekf;
  fusion::StrutFilterState x;
  x.nav.v_b_i = Vec3(1e-4, -2e-4, 0.5e-4);  // what the strapdown left before the rest
  x.nav.p_b_i = Vec3(0.01, 0.02, 0.8);
  const Vec3 g_b(0.0, 0.0, -9.81);
  imu::ImuSample sample;
  sample.f_i = Vec3(0.03, -0.02, 9.83);  // gravity plus a bias of (0.03, -0.02, 0.02)
  sample.w_i = Vec3(1e-3, -5e-4, 2e-4);  // the gyro's bias alone
  fusion::StrutEkf e{fusion::StrutEkfOptions{}};
  e.reset(x, sample, Vec3::Constant(0.05), Vec3::Constant(2e-3), StrutLengths::Constant(1e-6), StrutLengths::Zero());
  const fusion::MatS P0 = e.covariance();
  imu::ImuSample next = sample;
  next.t = 1e-3;
  ASSERT_EQ(e.propagateStationary(next, 1e-7, 2e-7), fusion::EkfStatus::Ok);
  EXPECT_EQ(e.state().p_b_i, x.nav.p_b_i);
  EXPECT_EQ(e.state().v_b_i, x.nav.v_b_i);
  EXPECT_TRUE(e.state().R_b_i.isApprox(x.nav.R_b_i, 0.0));
  EXPECT_DOUBLE_EQ(e.covariance()(kPos, kPos), P0(kPos, kPos) + 1e-14 * 1e-3);
  EXPECT_DOUBLE_EQ(e.covariance()(kTheta, kTheta), P0(kTheta, kTheta) + 4e-14 * 1e-3);
  EXPECT_EQ(e.covariance()(kVel, kVel), P0(kVel, kVel));  // the velocity is held, not integrated
  EXPECT_EQ(e.lastTransition(), fusion::MatNav::Identity());
  EXPECT_EQ(e.propagateStationary(next, 1e-7, 2e-7), fusion::EkfStatus::BadTimeStep);  // not after the last
  const double sigma_w = 1e-3, sigma_f = 1e-2;
  for (int k = 0; k < 2000; ++k) {
    next.t += 1e-3;
    ASSERT_EQ(e.propagateStationary(next, 1e-7, 2e-7), fusion::EkfStatus::Ok);
    EXPECT_EQ(e.updateStationary(next, g_b, 1e-5, sigma_w, sigma_f), 9);
  }
  EXPECT_LT(e.state().v_b_i.norm(), 1e-8);
  EXPECT_LT((e.bias().b_g - sample.w_i).norm(), 1e-6);
  EXPECT_LT((e.bias().b_a - Vec3(0.03, -0.02, 0.02)).norm(), 1e-4);
  EXPECT_TRUE(e.state().R_b_i.isApprox(x.nav.R_b_i, 0.0));  // the attitude is not pulled
  // a sigma of 0 leaves its block out
  EXPECT_EQ(e.updateStationary(next, g_b, 0.0, 0.0, sigma_f), 3);
}

}  // namespace
}  // namespace hexapose
