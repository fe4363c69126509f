// The banded normal equations and Levenberg-Marquardt solver (commission/src/banded_normal.hpp,
// banded_solver.hpp) on a small nonlinear chain-plus-border problem: H, g and the cost equal
// Problem::Evaluate's; the minimiser equals Ceres' own, also with a bound that holds; a
// rank-deficient problem, a failing cost function and the iteration limit each give their
// status and finite parameters.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <random>
#include <vector>

#include "../../commission/src/banded_normal.hpp"
#include "../../commission/src/banded_solver.hpp"
#include "random_cost.hpp"

namespace hexapose::commission::detail {
namespace {

using testing::RandomCost;

/// r = w (x - x0) on one block.
struct PriorResidual {
  double x0, w;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    r[0] = w * (x[0] - x0);
    return true;
  }
};

struct ChainProblem {
  std::vector<std::vector<double>> chain;
  std::vector<double> a = std::vector<double>(3, 0.1), b = std::vector<double>(9, 0.0), c = std::vector<double>(1, 0.5);
  std::unique_ptr<ceres::Problem> problem;
  std::vector<double*> chainPointers() {
    std::vector<double*> p;
    for (auto& x : chain) p.push_back(x.data());
    return p;
  }
  /// Every parameter, chain first.
  Eigen::VectorXd values() const {
    std::vector<double> v;
    for (const auto& x : chain) v.insert(v.end(), x.begin(), x.end());
    for (const auto* x : {&a, &b, &c}) v.insert(v.end(), x->begin(), x->end());
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<long>(v.size()));
  }
  void setValues(const Eigen::VectorXd& v) {
    long i = 0;
    for (auto& x : chain)
      for (double& e : x) e = v[i++];
    for (auto* x : {&a, &b, &c})
      for (double& e : *x) e = v[i++];
  }
};

/// n chain blocks, each residual reaching 4 consecutive ones and the border blocks a (3), b (9,
/// entries 2 and 7 held by a SubsetManifold), c (1, every third residual; a prior pulls it to
/// `c_prior`); two 6-row residuals per position, the first of every other one through the
/// loss (Loss::Tolerant: a tolerant loss whose rho'' > 0 takes the Corrector's other branch,
/// curved over the residuals' range, and Huber on the rest).
enum class Loss { None, Huber, Tolerant };
ChainProblem makeProblem(int n, double c_prior, Loss kind = Loss::Huber) {
  std::mt19937 rng(5);
  ChainProblem p;
  p.chain.assign(static_cast<size_t>(n), std::vector<double>(6, 0.0));
  p.problem = std::make_unique<ceres::Problem>();
  for (int j = 0; j + 3 < n; ++j) {
    std::vector<double*> blocks;
    std::vector<int> sizes;
    for (int q = 0; q < 4; ++q) {
      blocks.push_back(p.chain[static_cast<size_t>(j + q)].data());
      sizes.push_back(6);
    }
    blocks.push_back(p.a.data());
    sizes.push_back(3);
    blocks.push_back(p.b.data());
    sizes.push_back(9);
    if (j % 3 == 0) {
      blocks.push_back(p.c.data());
      sizes.push_back(1);
    }
    ceres::LossFunction* loss = nullptr;
    if (j % 2 == 0 && kind == Loss::Huber) loss = new ceres::HuberLoss(0.3);
    if (j % 2 == 0 && kind == Loss::Tolerant) loss = new ceres::TolerantLoss(5.0, 5.0);
    if (j % 2 == 1 && kind == Loss::Tolerant) loss = new ceres::HuberLoss(0.3);
    p.problem->AddResidualBlock(new RandomCost(sizes, 6, 0.05, 0.3, rng), loss, blocks);
    p.problem->AddResidualBlock(new RandomCost(sizes, 6, 0.05, 0.3, rng), nullptr, blocks);
  }
  // A 4-row residual on one chain block and a: the general (not 6-row) path.
  p.problem->AddResidualBlock(new RandomCost({6, 3}, 4, 0.05, 0.3, rng), nullptr, p.chain[1].data(), p.a.data());
  p.problem->AddResidualBlock(new ceres::AutoDiffCostFunction<PriorResidual, 1, 1>(new PriorResidual{c_prior, 30.0}),
                              nullptr, p.c.data());
  p.problem->SetManifold(p.b.data(), new ceres::SubsetManifold(9, {2, 7}));
  return p;
}

ceres::Solver::Summary solveWithCeres(ceres::Problem* problem) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  o.max_num_iterations = 200;
  o.function_tolerance = 1e-15;
  o.gradient_tolerance = 1e-15;
  o.parameter_tolerance = 1e-15;
  ceres::Solver::Summary s;
  ceres::Solve(o, problem, &s);
  return s;
}

BandedSolverOptions tightOptions() {
  BandedSolverOptions o;
  o.bandwidth = 3;
  o.threads = 2;
  o.max_iterations = 200;
  o.function_tolerance = 1e-15;
  o.gradient_tolerance = 1e-15;
  o.parameter_tolerance = 1e-15;
  return o;
}

TEST(BandedNormalEquations, EqualProblemEvaluate) {
  ChainProblem p = makeProblem(40, 0.3, Loss::Tolerant);
  p.setValues(Eigen::VectorXd::LinSpaced(p.values().size(), -0.3, 0.4));
  BandedLayout layout;
  std::string why;
  ASSERT_TRUE(makeBandedLayout(*p.problem, p.chainPointers(), 3, 2, &layout, &why)) << why;
  ASSERT_EQ(layout.groups.size(), 3u);  // two threads and the residuals between them
  NormalEquations h;
  ASSERT_TRUE(evaluateBanded(layout, 2, &h, nullptr, &why)) << why;

  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = layout.chain;
  eo.parameter_blocks.insert(eo.parameter_blocks.end(), layout.border.begin(), layout.border.end());
  double cost = 0.0;
  std::vector<double> gradient;
  ceres::CRSMatrix crs;
  ASSERT_TRUE(p.problem->Evaluate(eo, &cost, nullptr, &gradient, &crs));
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  const Eigen::MatrixXd JtJ = J.transpose() * J;
  const int nc = 6 * layout.n();
  ASSERT_EQ(JtJ.rows(), nc + layout.P);
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(JtJ.rows(), JtJ.cols());
  for (int j = 0; j < layout.n(); ++j) {
    for (int d = 0; d <= 3 && j + d < layout.n(); ++d) {
      dense.block<6, 6>(6 * j, 6 * (j + d)) = h.a(j, d);
      dense.block<6, 6>(6 * (j + d), 6 * j) = h.a(j, d).transpose();
    }
  }
  dense.topRightCorner(nc, layout.P) = h.B;
  dense.bottomLeftCorner(layout.P, nc) = h.B.transpose();
  dense.bottomRightCorner(layout.P, layout.P) = h.C;
  const double scale = JtJ.cwiseAbs().maxCoeff();
  EXPECT_LT((dense - JtJ).cwiseAbs().maxCoeff(), 1e-12 * scale);
  const Eigen::Map<const Eigen::VectorXd> g(gradient.data(), static_cast<long>(gradient.size()));
  EXPECT_LT((h.g - g).cwiseAbs().maxCoeff(), 1e-12 * g.cwiseAbs().maxCoeff());
  EXPECT_NEAR(h.cost, cost, 1e-12 * cost);
  // The held entries of b have no column; the tolerant loss was in its curved part somewhere.
  EXPECT_EQ(layout.P, 3 + 7 + 1);
}

TEST(BandedSolver, EqualsCeresSolution) {
  ChainProblem ours = makeProblem(40, 0.3), ref = makeProblem(40, 0.3);
  const ceres::Solver::Summary cs = solveWithCeres(ref.problem.get());
  ASSERT_EQ(cs.termination_type, ceres::CONVERGENCE) << cs.message;
  const BandedSolverSummary s = solveBanded(*ours.problem, ours.chainPointers(), tightOptions());
  ASSERT_EQ(s.status, BandedSolverStatus::Converged) << s.message;
  EXPECT_GT(s.iterations, 2);  // nonlinear: more than one Gauss-Newton step
  const Eigen::VectorXd x = ours.values(), x_ref = ref.values();
  EXPECT_LT((x - x_ref).cwiseAbs().maxCoeff(), 1e-9 * x_ref.cwiseAbs().maxCoeff());
  EXPECT_NEAR(s.final_cost, cs.final_cost, 1e-12 * cs.final_cost);
  EXPECT_LT(s.final_cost, s.initial_cost);
  EXPECT_EQ(ours.b[2], 0.0);  // held by the manifold
  EXPECT_EQ(ours.b[7], 0.0);
}

TEST(BandedSolver, RespectsALowerBound) {
  // The prior pulls c to -1; c >= 0 holds it at its bound. The reference: Ceres with c held at
  // 0 (the constrained minimum when the bound is active). Ceres' own bounded solve stops higher
  // here (its projected steps stall at the bound: ceres-solver issue 187).
  // No loss here: Gauss-Newton converges fast without Huber's curvature-dropping
  // correction, so that both minima are tight.
  ChainProblem ours = makeProblem(40, -1.0, Loss::None), held = makeProblem(40, -1.0, Loss::None),
               bounded = makeProblem(40, -1.0, Loss::None), free = makeProblem(40, -1.0, Loss::None);
  solveWithCeres(free.problem.get());
  ASSERT_LT(free.c[0], -0.1);  // the bound matters
  held.c[0] = 0.0;
  held.problem->SetParameterBlockConstant(held.c.data());
  const ceres::Solver::Summary hs = solveWithCeres(held.problem.get());
  ASSERT_EQ(hs.termination_type, ceres::CONVERGENCE) << hs.message;
  for (ChainProblem* p : {&ours, &bounded}) p->problem->SetParameterLowerBound(p->c.data(), 0, 0.0);
  const ceres::Solver::Summary bs = solveWithCeres(bounded.problem.get());

  BandedSolverOptions o = tightOptions();
  o.progress = std::getenv("HEXAPOSE_VERBOSE") != nullptr;
  const BandedSolverSummary s = solveBanded(*ours.problem, ours.chainPointers(), o);
  ASSERT_EQ(s.status, BandedSolverStatus::Converged) << s.message;
  EXPECT_EQ(ours.c[0], 0.0);
  const Eigen::VectorXd x = ours.values(), x_ref = held.values();
  // Both stop when a step no longer changes the cost in double precision: here a step of
  // 2e-8 (cost 459, gradient 3e-7), so x agrees to ~1e-8.
  EXPECT_LT((x - x_ref).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_NEAR(s.final_cost, hs.final_cost, 1e-12 * hs.final_cost);
  EXPECT_LE(s.final_cost, bs.final_cost * (1.0 + 1e-12));
  // Active, not merely reached: the gradient pushes c below its bound.
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = {ours.c.data()};
  std::vector<double> g;
  ASSERT_TRUE(ours.problem->Evaluate(eo, nullptr, nullptr, &g, nullptr));
  EXPECT_GT(g[0], 0.0);
}

/// r = x1 + x2 - 1: only the sum of two scalar blocks is seen.
struct SumResidual {
  template <typename T>
  bool operator()(const T* x1, const T* x2, T* r) const {
    r[0] = x1[0] + x2[0] - 1.0;
    return true;
  }
};

class FailingCost : public ceres::SizedCostFunction<1, 1> {
 public:
  explicit FailingCost(bool nan) : nan_(nan) {}
  bool Evaluate(double const* const*, double* r, double**) const override {
    r[0] = std::nan("");
    return nan_;
  }

 private:
  bool nan_;
};

TEST(BandedSolver, EveryOutcomeHasItsStatus) {
  {  // rank deficient: the minimum is a line; the parameters stay finite
    ChainProblem p = makeProblem(30, 0.3);
    std::vector<double> x1(1, 0.0), x2(1, 0.0);
    p.problem->AddResidualBlock(new ceres::AutoDiffCostFunction<SumResidual, 1, 1, 1>(new SumResidual), nullptr,
                                x1.data(), x2.data());
    const BandedSolverSummary s = solveBanded(*p.problem, p.chainPointers(), tightOptions());
    EXPECT_EQ(s.status, BandedSolverStatus::RankDeficient) << s.message;
    EXPECT_NE(s.message.find("singular"), std::string::npos) << s.message;
    EXPECT_TRUE(std::isfinite(x1[0]) && std::isfinite(x2[0]) && p.values().allFinite());
    EXPECT_NEAR(x1[0] + x2[0], 1.0, 1e-9);
    EXPECT_FALSE(s.usable());
  }
  {  // the iteration limit
    ChainProblem p = makeProblem(30, 0.3);
    BandedSolverOptions o = tightOptions();
    o.max_iterations = 1;
    const BandedSolverSummary s = solveBanded(*p.problem, p.chainPointers(), o);
    EXPECT_EQ(s.status, BandedSolverStatus::NoConvergence) << s.message;
    EXPECT_EQ(s.iterations, 1);
    EXPECT_TRUE(s.usable());
  }
  for (bool nan : {false, true}) {  // a cost function that fails, or returns NaN
    ChainProblem p = makeProblem(30, 0.3);
    std::vector<double> z(1, 0.0);
    p.problem->AddResidualBlock(new FailingCost(nan), nullptr, z.data());
    const Eigen::VectorXd start = p.values();
    const BandedSolverSummary s = solveBanded(*p.problem, p.chainPointers(), tightOptions());
    EXPECT_EQ(s.status, BandedSolverStatus::Failed);
    EXPECT_NE(s.message.find(nan ? "not finite" : "failed"), std::string::npos) << s.message;
    EXPECT_EQ(p.values(), start);  // nothing accepted: the start
  }
  {  // a residual reaching further than the bandwidth
    ChainProblem p = makeProblem(30, 0.3);
    BandedSolverOptions o = tightOptions();
    o.bandwidth = 2;
    const BandedSolverSummary s = solveBanded(*p.problem, p.chainPointers(), o);
    EXPECT_EQ(s.status, BandedSolverStatus::Failed);
    EXPECT_NE(s.message.find("bandwidth"), std::string::npos) << s.message;
  }
}

}  // namespace
}  // namespace hexapose::commission::detail
