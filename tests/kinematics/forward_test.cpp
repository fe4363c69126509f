#include "hexapose/kinematics/forward.hpp"

#include <gtest/gtest.h>

#include <random>

#include "alloc_counter.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "hexapose/kinematics/inverse.hpp"
#include "workspace_sampler.hpp"

namespace hexapose {
namespace {

struct RoundTripStats {
  int converged = 0;
  double worst_position = 0.0;
  double worst_rotation = 0.0;
  int max_iterations = 0;
};

RoundTripStats roundTrip(const Geometry& g, int poses, double position, double angle, unsigned seed) {
  std::mt19937_64 rng(seed);
  RoundTripStats stats;
  for (int i = 0; i < poses; ++i) {
    const Pose truth = test::samplePose(g, rng, position, angle);
    Pose solved;
    const FkSummary s = forwardKinematics(g, inverseKinematics(g, truth), g.T_b_p_home, &solved);
    if (s.converged()) ++stats.converged;
    const Vec6 e = poseError(truth, solved);
    stats.worst_position = std::max(stats.worst_position, e.head<3>().norm());
    stats.worst_rotation = std::max(stats.worst_rotation, e.tail<3>().norm());
    stats.max_iterations = std::max(stats.max_iterations, s.iterations);
  }
  return stats;
}

TEST(ForwardKinematics, RecoversTenThousandPosesFromHome) {
  const Geometry g = defaultMachineToolGeometry();
  const RoundTripStats s = roundTrip(g, 10000, 0.1, 15.0 * std::numbers::pi / 180.0, 1);
  EXPECT_EQ(s.converged, 10000);
  EXPECT_LT(s.worst_position, 1e-9);
  EXPECT_LT(s.worst_rotation, 1e-9);
  EXPECT_LE(s.max_iterations, 8);
}

TEST(ForwardKinematics, RecoversPosesOfTheGeneralNonCoplanarGeometry) {
  const Geometry g = io::loadGeometry(HEXAPOSE_SOURCE_DIR "/config/hexapods/general.yaml");
  ASSERT_NE(g.B_b.row(2).maxCoeff(), g.B_b.row(2).minCoeff()) << "base joints must not be coplanar";
  const RoundTripStats s = roundTrip(g, 10000, 0.1, 15.0 * std::numbers::pi / 180.0, 2);
  EXPECT_EQ(s.converged, 10000);
  EXPECT_LT(s.worst_position, 1e-9);
  EXPECT_LT(s.worst_rotation, 1e-9);
}

TEST(ForwardKinematics, TrackingSeedConvergesInFewIterations) {
  const Geometry g = defaultMachineToolGeometry();
  std::mt19937_64 rng(3);
  for (int i = 0; i < 1000; ++i) {
    const Pose truth = test::samplePose(g, rng, 0.1, 0.26);
    Vec6 xi;
    xi << 1e-3, 0, 0, 0, 0, 1e-3;  // one 1 kHz control cycle: 1 mm, 1 mrad
    Pose solved;
    const FkSummary s = forwardKinematics(g, inverseKinematics(g, truth), retract(truth, xi), &solved);
    ASSERT_TRUE(s.converged());
    EXPECT_LE(s.iterations, 3);
    EXPECT_LE(s.residual, 1e-12);
    EXPECT_GT(s.rcond, 1e-3);
    EXPECT_LT(poseError(truth, solved).norm(), 1e-10);
  }
}

TEST(ForwardKinematics, AllocatesNothing) {
  const Geometry g = defaultMachineToolGeometry();
  const Pose truth = Pose::fromRpy(Vec3(0.1, -0.05, 0.2), Vec3(0.05, -0.03, 0.85));
  const StrutLengths l = inverseKinematics(g, truth);
  Pose solved;
  const std::size_t before = test::allocationCount();
  Eigen::internal::set_is_malloc_allowed(false);  // Eigen asserts on heap use (debug builds)
  const FkSummary s = forwardKinematics(g, l, g.T_b_p_home, &solved);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(test::allocationCount() - before, 0u);
  EXPECT_TRUE(s.converged());
  // the counter itself works: a vector allocates (operator new) ... once its storage escapes:
  // an allocation nothing observes may be elided ([expr.new]; clang -O1 does, in the sanitizer
  // tree without UBSan's per-access checks)
  const std::size_t mark = test::allocationCount();
  std::vector<double> v(10);
  static volatile double* escaped = nullptr;
  escaped = v.data();
  EXPECT_NE(escaped, nullptr);
  EXPECT_GT(test::allocationCount(), mark);
}

// ... and so does a dynamic Eigen matrix, through std::malloc: the heap use that
// set_is_malloc_allowed(false) reports only in builds with assertions, so a Release
// no-allocation test relies on the counter seeing malloc.
TEST(AllocationCounter, SeesEigensMallocInRelease) {
  if (!test::mallocIsCounted()) GTEST_SKIP() << "sanitizer build: only operator new is counted";
  const std::size_t mark = test::allocationCount();
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(64, 0.0, 63.0);
  static double* volatile escape = nullptr;
  escape = x.data();
  EXPECT_EQ(x.sum(), 63.0 * 32.0);
  EXPECT_NE(escape, nullptr);
  EXPECT_GT(test::allocationCount(), mark);
}

TEST(ForwardKinematics, NonFiniteInputGivesNonFiniteStatus) {
  const Geometry g = defaultMachineToolGeometry();
  StrutLengths l = inverseKinematics(g, g.T_b_p_home);
  l[3] = std::numeric_limits<double>::quiet_NaN();
  Pose solved;
  EXPECT_EQ(forwardKinematics(g, l, g.T_b_p_home, &solved).status, FkStatus::NonFinite);
  Pose bad_seed = g.T_b_p_home;
  bad_seed.p.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(forwardKinematics(g, inverseKinematics(g, g.T_b_p_home), bad_seed, &solved).status, FkStatus::NonFinite);
}

TEST(ForwardKinematics, UnreachableLengthsNeverConverge) {
  const Geometry g = defaultMachineToolGeometry();
  // strut 1 far longer than the others: the platform joints 1 and 2 are 0.39 m apart, so no
  // pose can make l1 - l2 exceed that
  StrutLengths l = inverseKinematics(g, g.T_b_p_home);
  l[0] += 0.6;
  Pose solved;
  const FkSummary s = forwardKinematics(g, l, g.T_b_p_home, &solved);
  EXPECT_FALSE(s.converged());
  EXPECT_TRUE(s.status == FkStatus::MaxIterations || s.status == FkStatus::Singular) << toString(s.status);
  EXPECT_GT(s.residual, 1e-6);
  EXPECT_TRUE(s.out_of_stroke & 1u);
}

TEST(ForwardKinematics, ParallelStrutsAreSingular) {
  Geometry g = defaultMachineToolGeometry();
  for (int k = 0; k < 6; ++k) g.P_p.col(k) = Vec3(g.B_b(0, k), g.B_b(1, k), 0.0);  // all struts vertical
  std::string why;
  EXPECT_FALSE(isValid(g, &why));
  EXPECT_NE(why.find("singular"), std::string::npos) << why;
  Pose solved;
  const Pose seed = Pose::fromRpy(Vec3(0.01, 0.0, 0.0), g.T_b_p_home.p);
  const FkSummary s = forwardKinematics(g, inverseKinematics(g, g.T_b_p_home), seed, &solved);
  EXPECT_EQ(s.status, FkStatus::Singular);
}

TEST(ForwardKinematics, OptionsAreChecked) {
  FkOptions o;
  std::string why;
  EXPECT_TRUE(o.isValid(&why));
  o.max_iterations = 0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("max_iterations"), std::string::npos);
}

TEST(Geometry, ValidationNamesTheProblem) {
  std::string why;
  Geometry g = defaultMachineToolGeometry();
  EXPECT_TRUE(isValid(g, &why)) << why;
  Geometry repeated = g;
  repeated.B_b.col(3) = repeated.B_b.col(1);
  EXPECT_FALSE(isValid(repeated, &why));
  EXPECT_NE(why.find("base joints 2 and 4"), std::string::npos) << why;
  Geometry stroke = g;
  stroke.strut_min = 1.2;
  EXPECT_FALSE(isValid(stroke, &why));
  EXPECT_NE(why.find("min < max"), std::string::npos) << why;
  Geometry nan = g;
  nan.P_p(2, 5) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(isValid(nan, &why));
  EXPECT_NE(why.find("non-finite"), std::string::npos) << why;
  Geometry unreachable_home = g;
  unreachable_home.T_b_p_home.p.z() = 1.5;
  EXPECT_FALSE(isValid(unreachable_home, &why));
  EXPECT_NE(why.find("outside the stroke"), std::string::npos) << why;
}

}  // namespace
}  // namespace hexapose
