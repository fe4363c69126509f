// The peer solvers of fk-bench (hexapose::fk_peers) and its scenarios: every solver solves the
// tracking and cold cases to 1e-9 m / 1e-9 rad, every stress failure carries a status, and the
// scenarios are what their names say. Outcomes only: timing belongs to fk-bench itself.
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "alloc_counter.hpp"
#include "chart.hpp"
#include "hexapose/fk_peers/fk_bench.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "hexapose/kinematics/inverse.hpp"

namespace hexapose::fk_peers {
namespace {

Geometry general() { return io::loadGeometry(HEXAPOSE_SOURCE_DIR "/config/hexapods/general.yaml"); }

ScenarioOptions fewPoses(int poses) {
  ScenarioOptions o;
  o.poses = poses;
  o.seed = 7;
  return o;
}

void expectAllSolve(const Geometry& g, Scenario scenario, int poses) {
  const auto cases = makeScenario(g, scenario, fewPoses(poses));
  ASSERT_EQ(static_cast<int>(cases.size()), poses);
  for (const char* name : solverNames()) {
    auto solver = makeSolver(name, g);
    ASSERT_NE(solver, nullptr) << name;
    EXPECT_STREQ(solver->name(), name);
    for (size_t i = 0; i < cases.size(); ++i) {
      const SolveResult r = solver->solve(cases[i].lengths, cases[i].T_b_p_seed);
      ASSERT_EQ(r.status, SolveStatus::Converged) << name << " case " << i << ": " << r.detail;
      const Vec6 xi = poseError(cases[i].T_b_p_true, r.T_b_p);
      EXPECT_LT(xi.head<3>().norm(), 1e-9) << name << " case " << i;
      EXPECT_LT(xi.tail<3>().norm(), 1e-9) << name << " case " << i;
      // Every seed is off the solution, so a solver that converged took at least one step,
      // and none may need more than its configured limit.
      EXPECT_GE(r.iterations, 1) << name << " case " << i;
      EXPECT_LE(r.iterations, 100) << name << " case " << i;
    }
  }
}

TEST(FkPeers, EverySolverSolvesTrackingOnTheMachineTool) {
  expectAllSolve(defaultMachineToolGeometry(), Scenario::Tracking, 40);
}
TEST(FkPeers, EverySolverSolvesColdOnTheMachineTool) {
  expectAllSolve(defaultMachineToolGeometry(), Scenario::Cold, 40);
}
TEST(FkPeers, EverySolverSolvesTrackingAndColdOnTheGeneralGeometry) {
  expectAllSolve(general(), Scenario::Tracking, 20);
  expectAllSolve(general(), Scenario::Cold, 20);
}

// The two Ceres peers solve one problem (xi about the seed, through hexapose::lie) and differ
// only in how the Jacobian is formed. Exact derivatives both, so Levenberg-Marquardt takes the
// same steps: a wrong analytic Jacobian, or a core that Jets cannot differentiate, would show
// as different iteration counts or poses.
TEST(FkPeers, CeresAnalyticAndAutodiffTakeTheSameSteps) {
  const Geometry g = defaultMachineToolGeometry();
  auto analytic = makeSolver("ceres-analytic", g);
  auto autodiff = makeSolver("ceres-autodiff", g);
  for (Scenario scenario : {Scenario::Tracking, Scenario::Cold}) {
    const auto cases = makeScenario(g, scenario, fewPoses(30));
    for (size_t i = 0; i < cases.size(); ++i) {
      const SolveResult a = analytic->solve(cases[i].lengths, cases[i].T_b_p_seed);
      const SolveResult d = autodiff->solve(cases[i].lengths, cases[i].T_b_p_seed);
      ASSERT_EQ(a.status, SolveStatus::Converged) << toString(scenario) << " case " << i;
      ASSERT_EQ(d.status, SolveStatus::Converged) << toString(scenario) << " case " << i;
      EXPECT_EQ(a.iterations, d.iterations) << toString(scenario) << " case " << i;
      EXPECT_LT(poseError(a.T_b_p, d.T_b_p).norm(), 1e-12) << toString(scenario) << " case " << i;
    }
  }
}

TEST(FkPeers, StressFailuresAreReportedNeverSilent) {
  const Geometry g = defaultMachineToolGeometry();
  const auto cases = makeScenario(g, Scenario::Stress, fewPoses(40));
  ASSERT_GE(cases.size(), 20u);
  std::vector<std::unique_ptr<FkSolver>> owned;
  std::vector<FkSolver*> solvers;
  for (const char* name : solverNames()) {
    owned.push_back(makeSolver(name, g));
    solvers.push_back(owned.back().get());
  }
  BenchOptions o;
  o.rounds = 1;
  o.max_examples = 1000;
  const auto results = runBench(g, solvers, Scenario::Stress, cases, o);
  ASSERT_EQ(results.size(), solvers.size());
  for (const auto& r : results) {
    const int failures = r.reported_failures + r.inaccurate + r.other_solutions + r.silent_failures;
    EXPECT_NEAR(r.success_rate * r.solves + failures, r.solves, 1e-9) << r.solver;
    int counted = 0;
    for (const auto& s : r.failure_statuses) {
      EXPECT_FALSE(s.detail.empty()) << r.solver;
      counted += s.count;
    }
    EXPECT_EQ(counted, failures) << r.solver << ": every failure has a native status";
    ASSERT_EQ(static_cast<int>(r.examples.size()), failures) << r.solver;
    for (const auto& e : r.examples) {
      if (e.outcome == Outcome::ReportedFailure) {
        EXPECT_NE(e.status, SolveStatus::Converged) << r.solver;
      }
      if (e.outcome == Outcome::OtherSolution || e.outcome == Outcome::Inaccurate) {
        EXPECT_LE(e.length_residual_m, o.length_tolerance) << r.solver;
      }
      if (e.outcome == Outcome::Inaccurate) {
        EXPECT_LT(e.position_error_m, o.inaccurate_bound) << r.solver;
      }
      if (e.outcome == Outcome::SilentFailure) {
        EXPECT_GT(e.length_residual_m, o.length_tolerance) << r.solver;
      }
    }
  }
  EXPECT_EQ(results.front().solver, "hexapose");
  EXPECT_EQ(results.front().silent_failures, 0) << "hexapose never claims a pose that misses the lengths";
}

TEST(FkPeers, NonFiniteInputIsAStatusForEverySolver) {
  const Geometry g = defaultMachineToolGeometry();
  StrutLengths l = inverseKinematics(g, g.T_b_p_home);
  l[2] = std::numeric_limits<double>::quiet_NaN();
  for (const char* name : solverNames()) {
    auto solver = makeSolver(name, g);
    const SolveResult r = solver->solve(l, g.T_b_p_home);
    EXPECT_EQ(r.status, SolveStatus::NonFinite) << name << ": " << r.detail;
  }
}

TEST(FkPeers, UnknownNameGivesNoSolver) {
  EXPECT_EQ(makeSolver("newton-raphson", defaultMachineToolGeometry()), nullptr);
  ASSERT_EQ(solverNames().size(), 6u);
  EXPECT_STREQ(solverNames()[0], "hexapose");
}

TEST(FkPeers, NewtonSolversDoNotAllocatePerSolve) {
  const Geometry g = defaultMachineToolGeometry();
  const auto cases = makeScenario(g, Scenario::Tracking, fewPoses(20));
  for (const char* name : {"hexapose", "rpy-newton"}) {
    auto solver = makeSolver(name, g);
    solver->solve(cases[0].lengths, cases[0].T_b_p_seed);
    const auto before = test::allocationCount();
    Eigen::internal::set_is_malloc_allowed(false);
    for (const auto& c : cases) solver->solve(c.lengths, c.T_b_p_seed);
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_EQ(test::allocationCount() - before, 0u) << name;
  }
}

TEST(FkPeers, ScenariosAreWhatTheirNamesSay) {
  const Geometry g = defaultMachineToolGeometry();
  const ScenarioOptions o = fewPoses(50);
  for (const auto& c : makeScenario(g, Scenario::Tracking, o)) {
    const Vec6 xi = poseError(c.T_b_p_true, c.T_b_p_seed);
    EXPECT_NEAR(xi.head<3>().norm(), 1e-3, 1e-12);
    EXPECT_NEAR(xi.tail<3>().norm(), 1e-3, 1e-12);
    EXPECT_EQ(strokeViolations(g, c.lengths), 0u);
  }
  for (const auto& c : makeScenario(g, Scenario::Cold, o)) {
    EXPECT_LT(poseError(g.T_b_p_home, c.T_b_p_seed).norm(), 1e-15);
    EXPECT_LE((c.T_b_p_true.p - g.T_b_p_home.p).cwiseAbs().maxCoeff(), o.cold_position + 1e-12);
  }
  for (const auto& c : makeScenario(g, Scenario::Imu, o)) {
    EXPECT_NEAR(poseError(c.T_b_p_true, c.T_b_p_seed).head<3>().norm(), o.imu_position, 1e-12);
  }
  int edge = 0, singular = 0;
  for (const auto& c : makeScenario(g, Scenario::Stress, o)) {
    EXPECT_LT((inverseKinematics(g, c.T_b_p_true) - c.lengths).cwiseAbs().maxCoeff(), 1e-15);
    if (c.kind == CaseKind::StrokeEdge) {
      ++edge;
      EXPECT_EQ(strokeViolations(g, c.lengths), 0u);
      const double margin =
          std::min((c.lengths.array() - g.strut_min).minCoeff(), (g.strut_max - c.lengths.array()).minCoeff());
      EXPECT_LT(margin, o.stress_edge_fraction * (g.strut_max - g.strut_min));
    } else {
      ++singular;
      EXPECT_EQ(c.kind, CaseKind::NearSingular);
      EXPECT_LE(c.singular_value_ratio, o.stress_ratio_max * 1.01);
      EXPECT_GE(c.singular_value_ratio, o.stress_ratio_min * 0.5);
    }
  }
  EXPECT_EQ(edge, 25);
  EXPECT_EQ(singular, 25);
  std::string why;
  ScenarioOptions bad = o;
  bad.poses = 0;
  EXPECT_FALSE(bad.isValid(&why));
}

// The chart of KINSOL and hybrj follows the one tangent convention (R0 Exp(phi), right
// perturbation): its pose, and its Jacobian against central differences at a point away from
// the seed, where J_r(phi) differs from J_l(phi) and from the identity.
TEST(FkPeersChart, RightPerturbationAndJacobianMatchFiniteDifferences) {
  const Geometry g = general();
  const Mat3 R0 = expSO3(Vec3(0.05, -0.08, 0.12));
  Vec6 x;
  x << 0.01, -0.02, 0.78, 0.3, -0.2, 0.25;
  const Pose T = detail::chartPose(R0, x);
  EXPECT_LT((T.R - R0 * expSO3(x.tail<3>())).norm(), 1e-15);
  EXPECT_LT((T.p - x.head<3>()).norm(), 1e-15);
  const StrutLengths lengths = inverseKinematics(g, T) + StrutLengths::Constant(1e-3);
  Vec6 f;
  Mat66 J;
  ASSERT_TRUE(detail::evaluateChart(g, lengths, R0, x, &f, &J));
  EXPECT_LT((f - StrutLengths::Constant(-1e-3)).cwiseAbs().maxCoeff(), 1e-12);
  const double h = 1e-6;
  for (int i = 0; i < 6; ++i) {
    Vec6 fp;
    Vec6 fm;
    const Vec6 e = Vec6::Unit(i) * h;
    ASSERT_TRUE(detail::evaluateChart(g, lengths, R0, x + e, &fp, nullptr));
    ASSERT_TRUE(detail::evaluateChart(g, lengths, R0, x - e, &fm, nullptr));
    EXPECT_LT(((fp - fm) / (2.0 * h) - J.col(i)).cwiseAbs().maxCoeff(), 1e-8) << "column " << i;
  }
}

}  // namespace
}  // namespace hexapose::fk_peers
