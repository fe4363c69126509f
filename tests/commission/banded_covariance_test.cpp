// The banded Schur-complement covariance (commission/src/banded_covariance.hpp) against
// ceres::Covariance on a random chain-plus-border problem: the same marginal covariance of
// the border blocks (with a manifold, a Huber loss and a held entry), and a refusal when a
// border direction is not observed.
#include "../../commission/src/banded_covariance.hpp"
#include "random_cost.hpp"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <vector>

namespace hexapose::commission::detail {
namespace {

using testing::RandomCost;

struct ChainProblem {
  std::vector<std::vector<double>> chain;
  std::vector<double> a = std::vector<double>(3), b = std::vector<double>(9), c = std::vector<double>(1);
  std::unique_ptr<ceres::Problem> problem;
};

/// n chain blocks, each residual reaching 4 consecutive ones; border blocks a (3), b (9, two
/// entries held by a SubsetManifold) and c (1, seen only when `observe_c`).
ChainProblem makeProblem(int n, bool observe_c) {
  std::mt19937 rng(11);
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
    if (observe_c && j % 3 == 0) {
      blocks.push_back(p.c.data());
      sizes.push_back(1);
    }
    p.problem->AddResidualBlock(new RandomCost(sizes, 12, 0.0, 3.0, rng),
                                j % 2 == 0 ? new ceres::HuberLoss(1.0) : nullptr, blocks);
  }
  if (!observe_c)
    p.problem->AddResidualBlock(new RandomCost({3, 1}, 2, 0.0, 3.0, rng), nullptr, p.a.data(), p.c.data());
  p.problem->SetManifold(p.b.data(), new ceres::SubsetManifold(9, {2, 7}));
  // Move to the optimum so that the Huber weights are those of a solution.
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  o.max_num_iterations = 50;
  ceres::Solver::Summary s;
  ceres::Solve(o, p.problem.get(), &s);
  return p;
}

TEST(BandedCovariance, EqualsCeresCovariance) {
  ChainProblem p = makeProblem(60, true);
  std::vector<double*> chain;
  for (auto& c : p.chain) chain.push_back(c.data());
  const std::vector<double*> wanted = {p.a.data(), p.b.data(), p.c.data()};
  BandedCovarianceOptions o;
  o.bandwidth = 3;
  o.threads = 2;  // two threads' chain ranges and the residuals between them
  BandedCovariance cov;
  std::string why;
  ASSERT_TRUE(bandedCovariance(*p.problem, chain, wanted, o, &cov, &why)) << why;
  ASSERT_EQ(cov.ambient.size(), 3u);
  ASSERT_EQ(cov.tangent.rows(), 3 + 7 + 1);

  EXPECT_GT(cov.ambient[1](0, 0), 0.0);
#if defined(__SANITIZE_ADDRESS__)
  // ceres::Covariance frees, inside libceres, Eigen storage this build allocated with another
  // allocator setting (AddressSanitizer: bad free): the reference runs in the Release build.
  GTEST_SKIP() << "ceres::Covariance reference not run under AddressSanitizer";
#endif
  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::SPARSE_QR;  // DENSE_SVD: Eigen instantiated here and in libceres (ASan: bad free)
  copt.apply_loss_function = true;
  ceres::Covariance reference(copt);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (double* x : wanted) pairs.emplace_back(x, x);
  pairs.emplace_back(p.a.data(), p.c.data());
  ASSERT_TRUE(reference.Compute(pairs, p.problem.get()));
  const int sizes[3] = {3, 9, 1};
  double worst = 0.0, largest = 0.0;
  for (int k = 0; k < 3; ++k) {
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> ref(sizes[k], sizes[k]);
    reference.GetCovarianceBlock(wanted[static_cast<size_t>(k)], wanted[static_cast<size_t>(k)], ref.data());
    ASSERT_EQ(cov.ambient[static_cast<size_t>(k)].rows(), sizes[k]);
    worst = std::max(worst, (cov.ambient[static_cast<size_t>(k)] - Eigen::MatrixXd(ref)).cwiseAbs().maxCoeff());
    largest = std::max(largest, ref.cwiseAbs().maxCoeff());
  }
  // The joint tangent covariance: a's cross term with c (a at tangent 0..2, c at 10).
  double ac[3];
  reference.GetCovarianceBlockInTangentSpace(p.a.data(), p.c.data(), ac);
  for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(cov.tangent(i, 10) - ac[i]));
  EXPECT_GT(std::abs(ac[0]) + std::abs(ac[1]) + std::abs(ac[2]), 0.0);
  EXPECT_GT(largest, 0.0);
  EXPECT_LT(worst, 1e-9 * largest);
  // The held entries of b have no variance.
  EXPECT_EQ(cov.ambient[1](2, 2), 0.0);
  EXPECT_EQ(cov.ambient[1](7, 7), 0.0);
  EXPECT_GT(cov.ambient[1](0, 0), 0.0);
}

/// r = x1 + x2 - 1: only the sum of two scalar blocks is seen.
struct SumResidual {
  template <typename T>
  bool operator()(const T* x1, const T* x2, T* r) const {
    r[0] = x1[0] + x2[0] - 1.0;
    return true;
  }
};

TEST(BandedCovariance, RefusesAnUnobservedDirection) {
  ChainProblem p = makeProblem(30, false);
  std::vector<double*> chain;
  for (auto& c : p.chain) chain.push_back(c.data());
  BandedCovarianceOptions o;
  o.bandwidth = 3;
  BandedCovariance cov;
  std::string why;
  // Two blocks seen only through their sum: every diagonal entry is positive, the Schur
  // complement is singular.
  std::vector<double> x1(1, 0.0), x2(1, 0.0);
  p.problem->AddResidualBlock(new ceres::AutoDiffCostFunction<SumResidual, 1, 1, 1>(new SumResidual), nullptr,
                              x1.data(), x2.data());
  EXPECT_FALSE(bandedCovariance(*p.problem, chain, {p.a.data(), x1.data()}, o, &cov, &why));
  EXPECT_NE(why.find("rank deficient"), std::string::npos) << why;
  // A block no residual reaches has no information at all.
  p.problem->SetParameterBlockConstant(x2.data());
  std::vector<double> d(2, 0.0);
  p.problem->AddParameterBlock(d.data(), 2);
  EXPECT_FALSE(bandedCovariance(*p.problem, chain, {p.a.data(), d.data()}, o, &cov, &why));
  EXPECT_NE(why.find("not positive"), std::string::npos) << why;
  // With both fixed the rest is observable; a bandwidth narrower than the residuals' reach
  // is refused, not silently wrong.
  p.problem->SetParameterBlockConstant(d.data());
  EXPECT_TRUE(bandedCovariance(*p.problem, chain, {p.a.data(), x1.data()}, o, &cov, &why)) << why;
  o.bandwidth = 2;
  EXPECT_FALSE(bandedCovariance(*p.problem, chain, {p.a.data()}, o, &cov, &why));
  EXPECT_NE(why.find("bandwidth"), std::string::npos) << why;
}

}  // namespace
}  // namespace hexapose::commission::detail
