// The C API from C++: step() allocates nothing, statuses and names follow the library, and
// the wrapper gives exactly what fusion::PoseCorrector gives.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "alloc_counter.hpp"
#include "hexapose/c_api.h"
#include "hexapose/experiments/estimate_run.hpp"
#include "hexapose/fusion/pose_corrector.hpp"
#include "hexapose/io/machine_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"
#include "hexapose/kinematics/forward.hpp"
#include "hexapose/kinematics/inverse.hpp"

namespace {

using namespace hexapose;

/// A small excursion of the home pose at time t [s] (a few mm, a few mrad).
Pose movingPose(const Pose& home, double t) {
  return Pose::fromRpy(Vec3(2e-3 * std::sin(9.0 * t), -1e-3 * t, 3e-3 * std::sin(5.0 * t)),
                       home.p + Vec3(0.004 * std::sin(7.0 * t), 0.002 * t, -0.003 * std::sin(4.0 * t)));
}

void toArray(const Pose& T, double pose[7]) {
  const Eigen::Quaterniond q = T.quaternion();
  const double values[7] = {T.p.x(), T.p.y(), T.p.z(), q.w(), q.x(), q.y(), q.z()};
  for (int k = 0; k < 7; ++k) pose[k] = values[k];
}

/// Resets the C corrector and the C++ reference at home at rest, then steps both `steps`
/// cycles with a 40 Hz specific force (which a flex model turns into strut flex) and readings
/// wobbling by `wobble` [m]. Returns the largest difference of a strut correction or a fused
/// position coordinate [m], +Inf when a status differs.
double stepBoth(hexapose_corrector* c, fusion::PoseCorrector* reference, const Geometry& geometry, int steps,
                double wobble) {
  hexapose_imu_sample imu = {0.0, {0.0, 0.0, 9.81}, {0.0, 0.0, 0.0}};
  imu::ImuSample s;
  s.f_i = Vec3(0.0, 0.0, 9.81);
  const StrutLengths l0 = inverseKinematics(geometry, geometry.T_b_p_home);
  double lengths[6], commanded[7];
  for (int k = 0; k < 6; ++k) lengths[k] = l0[k];
  toArray(geometry.T_b_p_home, commanded);
  const double mismatch = std::numeric_limits<double>::infinity();
  if (hexapose_corrector_reset(c, &imu, lengths, nullptr) !=
      static_cast<int>(reference->reset(s, l0, geometry.T_b_p_home)))
    return mismatch;
  hexapose_corrector_output out;
  fusion::CorrectorOutput expected;
  double largest = 0.0;
  for (int step = 1; step <= steps; ++step) {
    imu.t = s.t = step * 1e-3;
    imu.f[0] = s.f_i.x() = 2.0 * std::sin(40.0 * imu.t);
    StrutLengths l = l0;
    for (int k = 0; k < 6; ++k) lengths[k] = l[k] = l0[k] + wobble * std::sin(step + 2.0 * k);
    const int status = hexapose_corrector_step(c, &imu, lengths, commanded, &out);
    if (status != static_cast<int>(reference->step(s, l, geometry.T_b_p_home, &expected))) return mismatch;
    for (int k = 0; k < 6; ++k)
      largest = std::max(largest, std::abs(out.corrections[k] - expected.strut_corrections[k]));
    for (int a = 0; a < 3; ++a) largest = std::max(largest, std::abs(out.pose_fused[a] - expected.T_b_p_fused.p[a]));
  }
  return largest;
}

/// stepBoth, bit for bit.
void expectSameSteps(hexapose_corrector* c, fusion::PoseCorrector* reference, const Geometry& geometry, int steps,
                     double wobble) {
  EXPECT_EQ(stepBoth(c, reference, geometry, steps, wobble), 0.0);
}

TEST(CApi, StepAllocatesNothingAndMatchesThePoseCorrector) {
  hexapose_geometry* g = nullptr;
  ASSERT_EQ(hexapose_geometry_default(&g), HEXAPOSE_OK);
  hexapose_corrector* c = nullptr;
  ASSERT_EQ(hexapose_corrector_create(g, nullptr, &c), HEXAPOSE_OK) << hexapose_last_error_message();
  const Geometry geometry = defaultMachineToolGeometry();
  fusion::PoseCorrector reference(geometry, fusion::CorrectorOptions{});

  hexapose_imu_sample imu = {0.0, {0.01, -0.02, 9.81}, {1e-4, 0.0, -2e-4}};
  imu::ImuSample s;
  s.f_i = Vec3(imu.f[0], imu.f[1], imu.f[2]);
  s.w_i = Vec3(imu.w[0], imu.w[1], imu.w[2]);
  const StrutLengths l0 = inverseKinematics(geometry, geometry.T_b_p_home);
  double lengths[6], commanded[7];
  for (int k = 0; k < 6; ++k) lengths[k] = l0[k];
  ASSERT_EQ(hexapose_corrector_reset(c, &imu, lengths, nullptr), HEXAPOSE_CORRECTOR_OK);
  ASSERT_EQ(reference.reset(s, l0, geometry.T_b_p_home), fusion::CorrectorStatus::Ok);

  hexapose_corrector_output out;
  fusion::CorrectorOutput expected;
  for (int step = 1; step <= 200; ++step) {
    const double t = step * 1e-3;
    const Pose T = movingPose(geometry.T_b_p_home, t);
    const StrutLengths l = inverseKinematics(geometry, T);
    for (int k = 0; k < 6; ++k) lengths[k] = l[k] + 1e-6 * std::sin(step + k);
    toArray(movingPose(geometry.T_b_p_home, t - 1e-3), commanded);
    imu.t = s.t = t;
    imu.f[0] = s.f_i.x() = 0.01 + 0.3 * std::sin(30.0 * t);

    const std::size_t before = test::allocationCount();
    Eigen::internal::set_is_malloc_allowed(false);
    const int status = hexapose_corrector_step(c, &imu, lengths, commanded, &out);
    Eigen::internal::set_is_malloc_allowed(true);
    ASSERT_EQ(test::allocationCount() - before, 0u) << "step " << step;

    StrutLengths l_measured;
    for (int k = 0; k < 6; ++k) l_measured[k] = lengths[k];
    const fusion::CorrectorStatus want =
        reference.step(s, l_measured,
                       Pose::fromQuaternion(Eigen::Quaterniond(commanded[3], commanded[4], commanded[5], commanded[6]),
                                            Vec3(commanded[0], commanded[1], commanded[2])),
                       &expected);
    ASSERT_EQ(status, static_cast<int>(want)) << "step " << step;
    for (int k = 0; k < 6; ++k) ASSERT_EQ(out.corrections[k], expected.strut_corrections[k]) << "step " << step;
    for (int a = 0; a < 3; ++a) ASSERT_EQ(out.pose_fused[a], expected.T_b_p_fused.p[a]);
    ASSERT_EQ(out.fk.iterations, expected.fk.iterations);
  }
  EXPECT_GT(std::abs(out.corrections[0]) + std::abs(out.corrections[3]), 0.0) << "a test that cannot see a mismatch";
  hexapose_corrector_free(c);
  hexapose_geometry_free(g);
}

TEST(CApi, StatusNamesAreTheLibrarys) {
  for (int s = 0; s <= HEXAPOSE_CORRECTOR_COMMAND_NON_FINITE; ++s) {
    EXPECT_STREQ(hexapose_corrector_status_string(s), fusion::toString(static_cast<fusion::CorrectorStatus>(s)));
  }
  EXPECT_STREQ(hexapose_corrector_status_string(HEXAPOSE_CORRECTOR_COMMAND_NON_FINITE + 1), "unknown");
  EXPECT_STREQ(hexapose_corrector_status_string(static_cast<int>(fusion::CorrectorStatus::CommandNonFinite)),
               fusion::toString(fusion::CorrectorStatus::CommandNonFinite));
  for (int s = 0; s <= HEXAPOSE_FK_NON_FINITE; ++s) {
    EXPECT_STREQ(hexapose_fk_status_string(s), toString(static_cast<FkStatus>(s)));
  }
}

TEST(CApi, FkMatchesTheLibraryAndAllocatesNothing) {
  hexapose_geometry* g = nullptr;
  ASSERT_EQ(hexapose_geometry_default(&g), HEXAPOSE_OK);
  const Geometry geometry = defaultMachineToolGeometry();
  const Pose T = movingPose(geometry.T_b_p_home, 0.3);
  const StrutLengths l = inverseKinematics(geometry, T);
  double lengths[6], pose[7], ik[6];
  for (int k = 0; k < 6; ++k) lengths[k] = l[k];
  hexapose_fk_summary summary;
  const std::size_t before = test::allocationCount();
  ASSERT_EQ(hexapose_fk(g, lengths, nullptr, nullptr, pose, &summary), HEXAPOSE_OK);
  ASSERT_EQ(hexapose_ik(g, pose, ik, nullptr), HEXAPOSE_OK);
  EXPECT_EQ(test::allocationCount() - before, 0u);
  Pose T_fk;
  const FkSummary want = forwardKinematics(geometry, l, geometry.T_b_p_home, &T_fk);
  EXPECT_EQ(summary.status, static_cast<int>(want.status));
  EXPECT_EQ(summary.iterations, want.iterations);
  for (int a = 0; a < 3; ++a) EXPECT_EQ(pose[a], T_fk.p[a]);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(ik[k], l[k], 1e-12);
  hexapose_geometry_free(g);
}

TEST(CApi, BadOptionsAndMachineFilesAreErrorsWithAMessage) {
  hexapose_geometry* g = nullptr;
  ASSERT_EQ(hexapose_geometry_default(&g), HEXAPOSE_OK);
  hexapose_corrector_options options;
  hexapose_corrector_options_default(&options);
  options.strut_length_sigma = -1.0;
  hexapose_corrector* c = reinterpret_cast<hexapose_corrector*>(&options);
  EXPECT_EQ(hexapose_corrector_create(g, &options, &c), HEXAPOSE_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(c, nullptr);
  EXPECT_NE(std::string(hexapose_last_error_message()).find("corrector options"), std::string::npos)
      << hexapose_last_error_message();
  EXPECT_EQ(hexapose_corrector_create_with_machine(g, "missing-machine.yaml", nullptr, &c), HEXAPOSE_ERROR_INPUT);
  EXPECT_NE(std::string(hexapose_last_error_message()).find("missing-machine.yaml"), std::string::npos)
      << hexapose_last_error_message();
  hexapose_geometry_free(g);
}

TEST(CApi, MachineFileGivesWhatThePoseCorrectorGivesWithThatModel) {
  const Geometry geometry = defaultMachineToolGeometry();
  const std::string path = ::testing::TempDir() + "capi-machine.yaml";
  io::saveMachine(path, fusion::nominalMachineModel(60.0, Vec3(2.1, 2.3, 3.7), 1.47e7, 3000.0, 5e-6, geometry.T_p_i.p),
                  "C API test");
  hexapose_geometry* g = nullptr;
  ASSERT_EQ(hexapose_geometry_default(&g), HEXAPOSE_OK);
  hexapose_corrector* c = nullptr;
  ASSERT_EQ(hexapose_corrector_create_with_machine(g, path.c_str(), nullptr, &c), HEXAPOSE_OK)
      << hexapose_last_error_message();
  fusion::CorrectorOptions options;
  options.machine = io::loadMachine(path);
  fusion::PoseCorrector reference(geometry, options);

  expectSameSteps(c, &reference, geometry, 50, 0.0);
  hexapose_corrector_free(c);
  hexapose_geometry_free(g);
  std::remove(path.c_str());
}

// A controller linking the C API (the LinuxCNC component does: default options, the sensor
// file, a machine file) runs what `hexapose estimate --machine` runs: the strut sigma from the
// file's encoder_resolution, and with the navigation-grade IMU the holding-gyro options.
TEST(CApi, DefaultOptionsWithSensorAndMachineFileAreEstimates) {
  const Geometry geometry = defaultMachineToolGeometry();
  const std::string sensor = HEXAPOSE_SOURCE_DIR "/config/sensors/navigation-grade.yaml";
  const std::string path = ::testing::TempDir() + "capi-machine-resolution.yaml";
  fusion::MachineModel machine =
      fusion::nominalMachineModel(60.0, Vec3(2.1, 2.3, 3.7), 1.47e7, 3000.0, 5e-6, geometry.T_p_i.p);
  machine.encoder_resolution = 1e-6;
  io::saveMachine(path, machine, "C API test");

  experiments::EstimateChoices choices;
  choices.machine = io::loadMachine(path);
  const fusion::CorrectorOptions expected_options = experiments::estimateCorrectorOptions(
      experiments::recordedSetup(geometry, io::loadSixAxisImu(sensor), 1000.0, 0.0, 0.0), choices);
  ASSERT_DOUBLE_EQ(expected_options.strut_length_sigma, 1e-6 / std::sqrt(12.0));
  ASSERT_TRUE(expected_options.compliance_consider) << "a quiet gyro: estimate adapts to it";
  fusion::PoseCorrector reference(geometry, expected_options);

  hexapose_corrector_options options;
  hexapose_corrector_options_default(&options);
  EXPECT_EQ(options.strut_length_sigma, 0.0) << "automatic";
  ASSERT_EQ(hexapose_corrector_options_from_sensor(sensor.c_str(), 1000.0, &options), HEXAPOSE_OK);
  hexapose_geometry* g = nullptr;
  ASSERT_EQ(hexapose_geometry_default(&g), HEXAPOSE_OK);
  hexapose_corrector* c = nullptr;
  ASSERT_EQ(hexapose_corrector_create_with_machine(g, path.c_str(), &options, &c), HEXAPOSE_OK)
      << hexapose_last_error_message();

  expectSameSteps(c, &reference, geometry, 100, 3e-7);
  hexapose_corrector_free(c);
  hexapose_geometry_free(g);
  std::remove(path.c_str());
}

// A stated process force (a cut) reaches the corrector through the options struct, as
// CorrectorOptions::process_force_sigma: the same steps as the C++ corrector with it, and not
// those of one without it.
TEST(CApi, ProcessForceSigmaReachesTheCorrector) {
  const Geometry geometry = defaultMachineToolGeometry();
  const std::string path = ::testing::TempDir() + "capi-machine-cut.yaml";
  io::saveMachine(path, fusion::nominalMachineModel(60.0, Vec3(2.1, 2.3, 3.7), 1.47e7, 3000.0, 5e-6, geometry.T_p_i.p),
                  "C API test");
  hexapose_corrector_options options;
  hexapose_corrector_options_default(&options);
  EXPECT_EQ(options.process_force_sigma, 0.0);
  options.process_force_sigma = 25.0;
  hexapose_geometry* g = nullptr;
  ASSERT_EQ(hexapose_geometry_default(&g), HEXAPOSE_OK);
  hexapose_corrector* c = nullptr;
  ASSERT_EQ(hexapose_corrector_create_with_machine(g, path.c_str(), &options, &c), HEXAPOSE_OK)
      << hexapose_last_error_message();
  fusion::CorrectorOptions with;
  with.machine = io::loadMachine(path);
  with.process_force_sigma = 25.0;
  fusion::PoseCorrector reference(geometry, with);
  expectSameSteps(c, &reference, geometry, 100, 3e-7);
  hexapose_corrector_free(c);
  // Without a flex model the stated force is refused with its name.
  EXPECT_EQ(hexapose_corrector_create(g, &options, &c), HEXAPOSE_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(hexapose_last_error_message()).find("process_force_sigma"), std::string::npos)
      << hexapose_last_error_message();
  // ... and it changes the steps (a test that could see it missing).
  ASSERT_EQ(hexapose_corrector_create_with_machine(g, path.c_str(), &options, &c), HEXAPOSE_OK);
  fusion::CorrectorOptions without = with;
  without.process_force_sigma = 0.0;
  fusion::PoseCorrector other(geometry, without);
  EXPECT_GT(stepBoth(c, &other, geometry, 100, 3e-7), 0.0);
  hexapose_corrector_free(c);
  hexapose_geometry_free(g);
  std::remove(path.c_str());
}

}  // namespace

// The band-limit inverse reaches the corrector through the options struct's flag: the C API
// designs the FIR from the sensor file's band limit at its rate as `hexapose estimate
// --band-limit-inverse` does (experiments::estimateCorrectorOptions), the same steps bit for
// bit; off, the steps are today's (estimate without the flag); on and off differ.
TEST(CApi, BandLimitInverseReachesTheCorrector) {
  const Geometry geometry = defaultMachineToolGeometry();
  const std::string sensor = HEXAPOSE_SOURCE_DIR "/config/sensors/mems-industrial.yaml";  // 200 Hz band limit
  const double rate = 1000.0;
  experiments::EstimateChoices choices;
  const experiments::EstimateSetup setup = experiments::recordedSetup(geometry, io::loadSixAxisImu(sensor), rate);
  const fusion::CorrectorOptions off_options = experiments::estimateCorrectorOptions(setup, choices);
  choices.band_limit_inverse = true;
  const fusion::CorrectorOptions on_options = experiments::estimateCorrectorOptions(setup, choices);
  ASSERT_NE(on_options.imu_band_limit_inverse, off_options.imu_band_limit_inverse) << "the sensor has a band limit";

  hexapose_corrector_options options;
  hexapose_corrector_options_default(&options);
  EXPECT_EQ(options.band_limit_inverse, 0) << "off by default";
  ASSERT_EQ(hexapose_corrector_options_from_sensor(sensor.c_str(), rate, &options), HEXAPOSE_OK);
  hexapose_geometry* g = nullptr;
  ASSERT_EQ(hexapose_geometry_default(&g), HEXAPOSE_OK);
  hexapose_corrector* off = nullptr;
  ASSERT_EQ(hexapose_corrector_create(g, &options, &off), HEXAPOSE_OK) << hexapose_last_error_message();
  options.band_limit_inverse = 1;
  hexapose_corrector* on = nullptr;
  ASSERT_EQ(hexapose_corrector_create(g, &options, &on), HEXAPOSE_OK) << hexapose_last_error_message();

  fusion::PoseCorrector on_reference(geometry, on_options), off_reference(geometry, off_options);
  expectSameSteps(on, &on_reference, geometry, 100, 3e-7);
  expectSameSteps(off, &off_reference, geometry, 100, 3e-7);
  // ... and the FIR changes the steps (a test that could see it missing).
  fusion::PoseCorrector other(geometry, off_options);
  EXPECT_GT(stepBoth(on, &other, geometry, 100, 3e-7), 0.0);
  hexapose_corrector_free(on);
  hexapose_corrector_free(off);

  // A band limit without the rate it was sampled at cannot be inverted: refused by name.
  options.imu_rate_hz = 0.0;
  hexapose_corrector* c = nullptr;
  EXPECT_EQ(hexapose_corrector_create(g, &options, &c), HEXAPOSE_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(c, nullptr);
  EXPECT_NE(std::string(hexapose_last_error_message()).find("band_limit_inverse"), std::string::npos)
      << hexapose_last_error_message();
  hexapose_geometry_free(g);
}
