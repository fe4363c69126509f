// One outcome vocabulary in fusion (issue 13): the enum tables, a status per cause in PoseEkf
// (a failed Cholesky is not NonFinite, a bad time step is neither), constructors that refuse
// invalid Options (HEXAPOSE_ENSURE), and noexcept on what PoseCorrector::step calls, checked
// by the compiler.
#include <gtest/gtest.h>

#include <limits>

#include "enum_table_suite.hpp"
#include "hexapose/fusion/card_pipeline.hpp"
#include "hexapose/fusion/ekf.hpp"
#include "hexapose/fusion/machine_model.hpp"
#include "hexapose/fusion/pipeline.hpp"
#include "hexapose/fusion/pose_corrector.hpp"
#include "hexapose/fusion/seeded_fk.hpp"
#include "hexapose/fusion/strut_ekf.hpp"
#include "hexapose/imu/strapdown.hpp"
#include "hexapose/kinematics/forward.hpp"
#include "hexapose/kinematics/inverse.hpp"
#include "hexapose/kinematics/pose.hpp"

namespace hexapose::test {
namespace {

using FusionEnums = ::testing::Types<fusion::EkfStatus, fusion::CardPipelineStatus>;
INSTANTIATE_TYPED_TEST_SUITE_P(Fusion, EnumTable, FusionEnums);

// --- what PoseCorrector::step calls outside pose_corrector.cpp, as the compiler sees it
// (the parameters only name types: noexcept() never evaluates its operand)
[[maybe_unused]] void stepCalleesAreNoexcept(const Geometry& g, const Pose& T, const Vec3& v, const Mat66& J,
                                             const StrutLengths& l, const imu::ImuSample& s, const Vec6& xi,
                                             const Mat3& R, const imu::NavState& x, const imu::ImuBias& bias,
                                             const fusion::StrutFlexModel& flex, const fusion::SagFeedForward& sag,
                                             const fusion::PlatformLoad& load, fusion::StrutEkf& ekf,
                                             fusion::PoseCorrector& corrector) {
  static_assert(noexcept(fusion::seededForwardKinematics(g, l, T, T, nullptr)));
  static_assert(noexcept(forwardKinematics(g, l, T, nullptr)));
  static_assert(noexcept(inverseKinematics(g, T, nullptr, nullptr)));
  static_assert(noexcept(retract(T, xi)));
  static_assert(noexcept(poseError(T, T)));
  static_assert(noexcept(T.act(v)));
  static_assert(noexcept(T * T));
  static_assert(noexcept(T.inverse()));
  static_assert(noexcept(T.allFinite()));
  static_assert(noexcept(expSO3(v)));
  static_assert(noexcept(logSO3(R)));
  static_assert(noexcept(fusion::platformLoadFromImu(v, v, v, v, v)));
  static_assert(noexcept(fusion::strutFlex(flex, J, load, nullptr)));
  static_assert(noexcept(fusion::strutFlexAccelJacobian(flex, J, R, nullptr)));
  static_assert(noexcept(fusion::sagFeedForward(sag, T, J, v, nullptr)));
  static_assert(noexcept(flex.enabled()));
  static_assert(noexcept(sag.enabled()));
  // with the bias given, as the filters call it (the default argument builds an ImuBias)
  static_assert(noexcept(imu::strapdownStep(x, s, s, v, nullptr, bias)));
  static_assert(noexcept(toString(fusion::EkfStatus::Ok)));
  static_assert(noexcept(toString(FkStatus::Converged)));
  static_assert(noexcept(ekf.propagate(s, v)));
  static_assert(noexcept(corrector.step(s, l, T, nullptr)));
}

fusion::PoseEkf startedEkf() {
  fusion::PoseEkf ekf;
  imu::NavState x;
  x.p_b_i = Vec3(0.0, 0.0, 0.8);
  ekf.reset(x, imu::ImuSample{0.0, Vec3(0.0, 0.0, 9.81), Vec3::Zero()});
  return ekf;
}

TEST(PoseEkfStatus, EachCauseHasItsOwnStatus) {
  const Pose T_b_i{Mat3::Identity(), Vec3(0.0, 0.0, 0.8)};
  fusion::PoseEkf ekf = startedEkf();
  EXPECT_EQ(ekf.updatePose(T_b_i, 1e-8 * Mat66::Identity()), fusion::EkfStatus::Ok);
  // a measurement covariance that makes H P H^T + R indefinite: the factorisation fails
  EXPECT_EQ(ekf.updatePose(T_b_i, -1.0 * Mat66::Identity()), fusion::EkfStatus::NotPositiveDefinite);
  Mat66 R_nan = 1e-8 * Mat66::Identity();
  R_nan(2, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ekf.updatePose(T_b_i, R_nan), fusion::EkfStatus::NonFinite);
  // a sample not after the previous one
  EXPECT_EQ(ekf.propagate(imu::ImuSample{0.0, Vec3(0.0, 0.0, 9.81), Vec3::Zero()}, Vec3(0.0, 0.0, -9.81)),
            fusion::EkfStatus::BadTimeStep);
  EXPECT_EQ(ekf.propagate(imu::ImuSample{1e-3, Vec3(0.0, 0.0, 9.81), Vec3::Zero()}, Vec3(0.0, 0.0, -9.81)),
            fusion::EkfStatus::Ok);
  EXPECT_STREQ(toString(fusion::EkfStatus::NotPositiveDefinite), "not_positive_definite");
}

TEST(EnsureDeathTest, ConstructorsRefuseInvalidOptions) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  fusion::EkfOptions bad;
  bad.gate_chi2 = -1.0;
  EXPECT_DEATH(fusion::PoseEkf{bad}, "precondition 'options.isValid\\(\\)' failed: gate_chi2 must be > 0");
  fusion::CorrectorOptions corrector;
  corrector.ekf.gate_chi2 = 0.0;
  std::string why;
  ASSERT_FALSE(corrector.isValid(&why));
  EXPECT_DEATH(fusion::PipelineStepper(defaultMachineToolGeometry(), corrector), "isValid\\(\\)' failed: ");
}

}  // namespace
}  // namespace hexapose::test
