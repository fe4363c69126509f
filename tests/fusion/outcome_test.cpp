// One outcome vocabulary in fusion (issue 13): the enum tables, a status per cause in PoseEkf
// (a failed Cholesky is not NonFinite, a bad time step is neither), constructors that refuse
// invalid Options (HEXAPOSE_ENSURE), and noexcept on what PoseCorrector::step calls, checked
// by the compiler.
#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include "enum_table_suite.hpp"
#include "hexapose/fusion/card_pipeline.hpp"
#include "hexapose/fusion/correction_law.hpp"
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

using FusionEnums =
    ::testing::Types<fusion::EkfStatus, fusion::CardPipelineStatus, fusion::CorrectorStatus, fusion::CorrectionStatus>;
INSTANTIATE_TYPED_TEST_SUITE_P(Fusion, EnumTable, FusionEnums);

// The correction law's statuses were kebab-case before issue 13: the old spelling still
// parses (an old closed-loop log), the new one is what is written.
TEST(CorrectionStatusNames, OldSpellingStillParses) {
  using fusion::CorrectionStatus;
  EXPECT_EQ(parseEnum<CorrectionStatus>("integrator-held"), CorrectionStatus::IntegratorHeld);
  EXPECT_EQ(parseEnum<CorrectionStatus>("non-finite"), CorrectionStatus::NonFinite);
  EXPECT_EQ(parseEnum<CorrectionStatus>("not-initialised"), CorrectionStatus::NotInitialised);
  EXPECT_STREQ(toString(CorrectionStatus::IntegratorHeld), "integrator_held");
  // the corrector's names were snake_case already and are unchanged (estimate.csv's status column)
  EXPECT_STREQ(toString(fusion::CorrectorStatus::EncoderFallback), "encoder_fallback");
  EXPECT_STREQ(toString(fusion::CorrectorStatus::CommandNonFinite), "command_non_finite");
}

// --- what PoseCorrector::step calls outside pose_corrector.cpp, as the compiler sees it
// (the parameters only name types: noexcept() never evaluates its operand)
[[maybe_unused]] void stepCalleesAreNoexcept(
    const Geometry& g, const Pose& T, const Vec3& v, const Mat66& J, const StrutLengths& l, const imu::ImuSample& s,
    const Vec6& xi, const Mat3& R, const imu::NavState& x, const imu::ImuBias& bias, const fusion::StrutFlexModel& flex,
    const fusion::SagFeedForward& sag, const fusion::PlatformLoad& load, fusion::StrutEkf& ekf,
    fusion::PoseCorrector& corrector, const fusion::StrutFilterState& xs, const fusion::StrutLoadInput& strut_load,
    const fusion::VecS& dx, const FkSummary& fk, fusion::CorrectionLaw& law, const fusion::CorrectionInput& law_in) {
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
  static_assert(noexcept(fk.converged()));
  // the per-strut filter PoseCorrector::step drives: its steps and every accessor
  static_assert(noexcept(ekf.propagate(s, v, 1.0)));
  static_assert(noexcept(ekf.updateStruts(g, l, l, strut_load, nullptr)));
  static_assert(noexcept(ekf.reseedPose(T, 0.0, s, 0.0, 0.0, 0.0)));
  static_assert(noexcept(ekf.reseedBacklash(0, 0.0, 0.0)));
  static_assert(noexcept(ekf.shiftBacklash(0, 0.0)));
  static_assert(noexcept(ekf.clampBacklash(l)));
  static_assert(noexcept(ekf.x()));
  static_assert(noexcept(ekf.state()));
  static_assert(noexcept(ekf.bias()));
  static_assert(noexcept(ekf.covariance()));
  static_assert(noexcept(ekf.lastTransition()));
  static_assert(noexcept(ekf.priorState()));
  static_assert(noexcept(ekf.priorCovariance()));
  static_assert(noexcept(ekf.lastSample()));
  static_assert(noexcept(ekf.lastMahalanobis2()));
  static_assert(noexcept(fusion::predictEncoders(g, xs, strut_load, nullptr, nullptr)));
  static_assert(noexcept(fusion::retract(xs, dx)));
  static_assert(noexcept(corrector.ekf()));
  static_assert(noexcept(corrector.gravity()));
  static_assert(noexcept(corrector.machine()));
  static_assert(noexcept(toString(fusion::CorrectorStatus::Ok)));
  // the correction law the controller runs after it, each servo cycle
  static_assert(noexcept(law.step(law_in, nullptr)));
  static_assert(noexcept(law.options()));
  static_assert(noexcept(toString(fusion::CorrectionStatus::Ok)));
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

// --- constructors refuse invalid Options with std::invalid_argument naming the option and its value
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <class Options>
struct BadOption {
  std::function<void(Options&)> spoil;
  std::string message;  ///< what the constructor's exception says, exactly
};
template <class Options>
void PrintTo(const BadOption<Options>& c, std::ostream* os) {
  *os << c.message;
}

/// The message of the std::invalid_argument `construct` throws ("" when it does not throw).
std::string invalidArgument(const std::function<void()>& construct) {
  try {
    construct();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

class CorrectorOptionsRefused : public ::testing::TestWithParam<BadOption<fusion::CorrectorOptions>> {};
TEST_P(CorrectorOptionsRefused, ByPoseCorrectorNamingTheOption) {
  fusion::CorrectorOptions o;
  GetParam().spoil(o);
  std::string why;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_EQ("CorrectorOptions." + why, GetParam().message);
  EXPECT_EQ(invalidArgument([&] { fusion::PoseCorrector(defaultMachineToolGeometry(), o); }), GetParam().message);
}
INSTANTIATE_TEST_SUITE_P(
    Fusion, CorrectorOptionsRefused,
    ::testing::Values(
        BadOption<fusion::CorrectorOptions>{[](auto& o) { o.strut_gate_chi2 = -1.0; },
                                            "CorrectorOptions.strut_gate_chi2: must be finite and > 0, got -1"},
        BadOption<fusion::CorrectorOptions>{[](auto& o) { o.max_time_gap = kInf; },
                                            "CorrectorOptions.max_time_gap: must be finite and > 0, got inf"},
        BadOption<fusion::CorrectorOptions>{[](auto& o) { o.imu_delay = 0.2; },
                                            "CorrectorOptions.imu_delay: must be in [0, 0.1) s, got 0.2"},
        BadOption<fusion::CorrectorOptions>{[](auto& o) { o.nis_window = 0; },
                                            "CorrectorOptions.nis_window: must be >= 1, got 0"},
        BadOption<fusion::CorrectorOptions>{[](auto& o) { o.relock_cycles = 0; },
                                            "CorrectorOptions.relock_cycles: must be >= 1, got 0"},
        BadOption<fusion::CorrectorOptions>{[](auto& o) { o.frozen_encoder_travel = kNaN; },
                                            "CorrectorOptions.frozen_encoder_travel: must be finite and >= 0, got nan"},
        BadOption<fusion::CorrectorOptions>{
            [](auto& o) { o.compliance.strut_stiffness = -1.0; },
            "CorrectorOptions.compliance.strut_stiffness: must be finite and >= 0, got -1"},
        BadOption<fusion::CorrectorOptions>{
            [](auto& o) { o.ekf.accel_noise_density = kNaN; },
            "CorrectorOptions.ekf.accel_noise_density: must be finite and >= 0, got nan"},
        BadOption<fusion::CorrectorOptions>{[](auto& o) { o.fk.max_iterations = 0; },
                                            "CorrectorOptions.fk.max_iterations: must be >= 1, got 0"},
        BadOption<fusion::CorrectorOptions>{[](auto& o) { o.machine.backlash[2] = -1e-6; },
                                            "CorrectorOptions.machine.backlash: must be finite and >= 0"}));

class StrutEkfOptionsRefused : public ::testing::TestWithParam<BadOption<fusion::StrutEkfOptions>> {};
TEST_P(StrutEkfOptionsRefused, ByStrutEkfNamingTheOption) {
  fusion::StrutEkfOptions o;
  GetParam().spoil(o);
  EXPECT_EQ(invalidArgument([&] { fusion::StrutEkf{o}; }), GetParam().message);
}
INSTANTIATE_TEST_SUITE_P(
    Fusion, StrutEkfOptionsRefused,
    ::testing::Values(
        BadOption<fusion::StrutEkfOptions>{[](auto& o) { o.strut_gate_chi2 = 0.0; },
                                           "StrutEkfOptions.strut_gate_chi2: must be finite and > 0, got 0"},
        BadOption<fusion::StrutEkfOptions>{[](auto& o) { o.backlash_random_walk = -1e-9; },
                                           "StrutEkfOptions.backlash_random_walk: must be finite and >= 0, got -1e-09"},
        BadOption<fusion::StrutEkfOptions>{[](auto& o) { o.time_offset_random_walk = kInf; },
                                           "StrutEkfOptions.time_offset_random_walk: must be finite and >= 0, got inf"},
        BadOption<fusion::StrutEkfOptions>{[](auto& o) { o.nav.gyro_noise_density = -1.0; },
                                           "StrutEkfOptions.nav.gyro_noise_density: must be finite and >= 0, got -1"}));

class CorrectionLawOptionsRefused : public ::testing::TestWithParam<BadOption<fusion::CorrectionLawOptions>> {};
TEST_P(CorrectionLawOptionsRefused, ByCorrectionLawNamingTheOption) {
  fusion::CorrectionLawOptions o;
  GetParam().spoil(o);
  const fusion::MachineModel model;
  EXPECT_EQ(invalidArgument([&] { fusion::CorrectionLaw(defaultMachineToolGeometry(), model, Vec3(0, 0, -9.81), o); }),
            GetParam().message);
}
INSTANTIATE_TEST_SUITE_P(
    Fusion, CorrectionLawOptionsRefused,
    ::testing::Values(
        BadOption<fusion::CorrectionLawOptions>{[](auto& o) { o.integral_gain = -1.0; },
                                                "CorrectionLawOptions.integral_gain: must be finite and >= 0, got -1"},
        BadOption<fusion::CorrectionLawOptions>{[](auto& o) { o.sample_period = 0.0; },
                                                "CorrectionLawOptions.sample_period: must be finite and > 0, got 0"},
        BadOption<fusion::CorrectionLawOptions>{
            [](auto& o) { o.max_correction_rate = kInf; },
            "CorrectionLawOptions.max_correction_rate: must be finite and > 0, got inf"}));

TEST(OptionsRefused, ValidOptionsConstructAndAnInvalidModelIsNamed) {
  EXPECT_EQ(invalidArgument([] { fusion::PoseCorrector(defaultMachineToolGeometry(), fusion::CorrectorOptions{}); }),
            "");
  EXPECT_EQ(invalidArgument([] { fusion::StrutEkf{fusion::StrutEkfOptions{}}; }), "");
  fusion::MachineModel model;
  EXPECT_EQ(invalidArgument([&] { fusion::CorrectionLaw(defaultMachineToolGeometry(), model, Vec3(0, 0, -9.81)); }),
            "");
  model.imu.time_offset = 0.5;
  EXPECT_EQ(invalidArgument([&] { fusion::CorrectionLaw(defaultMachineToolGeometry(), model, Vec3(0, 0, -9.81)); }),
            "MachineModel.time_offset: must be finite and within +-0.1 s");
}

TEST(EnsureDeathTest, ConstructorsRefuseInvalidOptions) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  fusion::EkfOptions bad;
  bad.gate_chi2 = -1.0;
  EXPECT_DEATH(fusion::PoseEkf{bad},
               "precondition 'options.isValid\\(\\)' failed: gate_chi2: must be finite and > 0, got -1");
  fusion::CorrectorOptions corrector;
  corrector.ekf.gate_chi2 = 0.0;
  std::string why;
  ASSERT_FALSE(corrector.isValid(&why));
  EXPECT_DEATH(fusion::PipelineStepper(defaultMachineToolGeometry(), corrector), "isValid\\(\\)' failed: ");
}

}  // namespace
}  // namespace hexapose::test
