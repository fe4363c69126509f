// The banded Schur-complement covariance (commission/src/banded_covariance.hpp) against
// ceres::Covariance on a random chain-plus-border problem: the same marginal covariance of
// the border blocks (with a manifold, a Huber loss and a held entry), and a refusal when a
// border direction is not observed.
#include "../../commission/src/banded_covariance.hpp"
#include "random_cost.hpp"

#include <ceres/ceres.h>
#include <ceres/normal_prior.h>
#include <gtest/gtest.h>

#include <algorithm>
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

// The sandwich of correlated rows (CorrelatedRows, the recursion of banded_covariance.hpp)
// against the brute-force dense one, H^-1 J^T Sigma J H^-1 over the whole problem, on a small
// chain-plus-border problem without a loss: six-row residual blocks, each row an AR(1) chain
// along them with rests (rho 1), breaks (rho 0) and partial correlations, once with the
// quantisation's shares (a = 0, c = 1), once with a white rest, row scales and a + c != 1, and
// once with each row's chain in its own order of the blocks.
TEST(BandedCovariance, CorrelatedRowsEqualTheDenseSandwich) {
  const int n = 24;
  std::mt19937 rng(5);
  std::vector<std::vector<double>> chain_values(n, std::vector<double>(6, 0.0));
  std::vector<double> a(3, 0.0), b(9, 0.0);
  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> ids, correlated_ids;
  for (int j = 0; j + 3 < n; ++j) {
    std::vector<double*> blocks;
    std::vector<int> sizes;
    for (int q = 0; q < 4; ++q) {
      blocks.push_back(chain_values[static_cast<size_t>(j + q)].data());
      sizes.push_back(6);
    }
    blocks.push_back(a.data());
    sizes.push_back(3);
    blocks.push_back(b.data());
    sizes.push_back(9);
    // two residual blocks per chain position: the second correlated along the chain
    ids.push_back(problem.AddResidualBlock(new RandomCost(sizes, 4, 0.0, 1.0, rng), nullptr, blocks));
    ids.push_back(problem.AddResidualBlock(new RandomCost(sizes, 6, 0.0, 1.0, rng), nullptr, blocks));
    correlated_ids.push_back(ids.back());
  }
  for (double* x : {a.data(), b.data()}) {
    const int size = x == a.data() ? 3 : 9;
    ids.push_back(problem.AddResidualBlock(new RandomCost({size}, size, 0.0, 1.0, rng), nullptr, x));
  }
  problem.SetManifold(b.data(), new ceres::SubsetManifold(9, {2, 7}));
  std::vector<double*> chain;
  for (auto& c : chain_values) chain.push_back(c.data());
  const std::vector<double*> wanted = {a.data(), b.data()};

  // The dense Jacobian over chain then border (b in its tangent space), rows in `ids` order.
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = chain;
  eo.parameter_blocks.push_back(a.data());
  eo.parameter_blocks.push_back(b.data());
  eo.residual_blocks = ids;
  ceres::CRSMatrix crs;
  ASSERT_TRUE(problem.Evaluate(eo, nullptr, nullptr, nullptr, &crs));
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int q = crs.rows[static_cast<size_t>(r)]; q < crs.rows[static_cast<size_t>(r) + 1]; ++q)
      J(r, crs.cols[static_cast<size_t>(q)]) = crs.values[static_cast<size_t>(q)];
  ASSERT_EQ(J.cols(), 6 * n + 3 + 7);
  std::vector<int> first_row(ids.size());
  for (size_t i = 0, row = 0; i < ids.size(); ++i) {
    first_row[i] = static_cast<int>(row);
    row += static_cast<size_t>(problem.GetCostFunctionForResidualBlock(ids[i])->num_residuals());
  }
  const Eigen::MatrixXd H_inv = (J.transpose() * J).inverse();
  const long P = 10, o = 6L * n;

  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int variant = 0; variant < 3; ++variant) {
    CorrelatedRows c;
    c.blocks = correlated_ids;
    c.rows = 6;
    const size_t m = correlated_ids.size();
    // variant 2: each row's chain in its own order (QuantisationCorrelation::Position's sort)
    std::vector<std::vector<int>> order(6, std::vector<int>(m));
    for (auto& o : order) {
      for (size_t i = 0; i < m; ++i) o[i] = static_cast<int>(i);
      if (variant == 2) std::shuffle(o.begin(), o.end(), rng);
    }
    if (variant == 2) c.order = order;
    c.rho.resize(6 * m);
    for (size_t i = 0; i < 6 * m; ++i) {
      const double x = u(rng);
      c.rho[i] = x < 0.3 ? 1.0 : x < 0.4 ? 0.0 : u(rng);  // rests, breaks, partial
    }
    c.correlated_share = variant == 0 ? 1.0 : 0.6;
    c.white_share = variant == 0 ? 0.0 : 0.7;
    if (variant == 1)
      for (size_t i = 0; i < 6 * m; ++i) c.scale.push_back(0.5 + u(rng));
    // Sigma: identity except the correlated rows, scale_i scale_j (a delta_ij + c R_ij).
    Eigen::MatrixXd Sigma = Eigen::MatrixXd::Identity(J.rows(), J.rows());
    auto row_of = [&](size_t i) {
      return first_row[static_cast<size_t>(std::find(ids.begin(), ids.end(), correlated_ids[i]) - ids.begin())];
    };
    for (int k = 0; k < 6; ++k) {
      const std::vector<int>& o = order[static_cast<size_t>(k)];
      for (size_t p = 0; p < m; ++p) {
        double R = 1.0;
        for (size_t q = p; q < m; ++q) {  // sequence positions p <= q: blocks o[p], o[q]
          if (q > p) R *= c.rho[6 * q + static_cast<size_t>(k)];
          const size_t i = static_cast<size_t>(o[p]), j = static_cast<size_t>(o[q]);
          const double si = c.scale.empty() ? 1.0 : c.scale[6 * i + static_cast<size_t>(k)];
          const double sj = c.scale.empty() ? 1.0 : c.scale[6 * j + static_cast<size_t>(k)];
          const double v = si * sj * (c.correlated_share * R + (i == j ? c.white_share : 0.0));
          Sigma(row_of(i) + k, row_of(j) + k) = Sigma(row_of(j) + k, row_of(i) + k) = v;
        }
      }
    }
    const Eigen::MatrixXd dense = (H_inv * J.transpose() * Sigma * J * H_inv).block(o, o, P, P);
    const Eigen::MatrixXd white = H_inv.block(o, o, P, P);

    BandedCovarianceOptions opt;
    opt.bandwidth = 3;
    opt.threads = 2;
    BandedCovariance cov;
    std::string why;
    ASSERT_TRUE(bandedCovariance(problem, chain, wanted, opt, &cov, &why, nullptr, &c)) << why;
    ASSERT_EQ(cov.tangent.rows(), P);
    const double scale = dense.cwiseAbs().maxCoeff();
    EXPECT_LT((cov.tangent - dense).cwiseAbs().maxCoeff(), 1e-9 * scale) << "variant " << variant;
    EXPECT_LT((cov.white_tangent - white).cwiseAbs().maxCoeff(), 1e-9 * scale) << "variant " << variant;
    // The correlation matters here (the check is not of the white part alone).
    EXPECT_GT((dense - white).cwiseAbs().maxCoeff(), 0.1 * white.diagonal().maxCoeff()) << "variant " << variant;
    // The held entries of b stay without variance.
    EXPECT_EQ(cov.ambient[1](2, 2), 0.0);
  }
  // A correlated block that is not in the problem is refused by name.
  CorrelatedRows bad;
  bad.blocks = {nullptr};
  bad.rows = 6;
  bad.rho = std::vector<double>(6, 0.0);
  BandedCovariance cov;
  std::string why;
  BandedCovarianceOptions opt;
  opt.bandwidth = 3;
  EXPECT_FALSE(bandedCovariance(problem, chain, wanted, opt, &cov, &why, nullptr, &bad));
  EXPECT_NE(why.find("not in the problem"), std::string::npos) << why;
}

/// r = b - y (one row), reaching chain block c without depending on it (so the chain is only
/// in the layout): a strut reading one count while it stands, b what the reading measures.
class StandingReading : public ceres::SizedCostFunction<1, 6, 1> {
 public:
  explicit StandingReading(double y) : y_(y) {}
  bool Evaluate(double const* const* x, double* r, double** J) const override {
    r[0] = x[1][0] - y_;
    if (J != nullptr) {
      if (J[0] != nullptr) std::fill(J[0], J[0] + 6, 0.0);
      if (J[1] != nullptr) J[1][0] = 1.0;
    }
    return true;
  }

 private:
  double y_;
};

// A rest: N readings of one standing error (rho 1 between them, the quantisation's shares
// a = 0, c = 1). The white sigma treats them as N readings, sigma^2 = 1 / (N + 1 / p^2) with
// a prior of sigma p; the sandwich keeps the one error, (N^2 + 1 / p^2) / (N + 1 / p^2)^2,
// which tends to one reading's variance (1) however long the rest. Travelling a count or more
// between the readings (rho 0) gives the white sigma back, and so does no correlation at all.
TEST(BandedCovariance, ARestIsOneErrorHoweverLong) {
  std::mt19937 rng(3);
  for (const int N : {10, 100, 1000}) {
    std::vector<std::vector<double>> chain_values(static_cast<size_t>(N), std::vector<double>(6, 0.0));
    std::vector<double> b(1, 0.0);
    ceres::Problem problem;
    CorrelatedRows rest;
    rest.rows = 1;
    rest.correlated_share = 1.0;
    rest.white_share = 0.0;
    std::vector<double*> chain;
    for (auto& c : chain_values) {
      chain.push_back(c.data());
      rest.blocks.push_back(problem.AddResidualBlock(new StandingReading(0.3), nullptr, c.data(), b.data()));
      problem.AddResidualBlock(new RandomCost({6}, 6, 0.0, 1.0, rng), nullptr, c.data());  // the chain seen alone
    }
    const double p = 0.5;  // the prior's sigma on b
    problem.AddResidualBlock(
        new ceres::NormalPrior(Eigen::Matrix<double, 1, 1>::Constant(1.0 / p), Eigen::VectorXd::Zero(1)), nullptr,
        b.data());
    BandedCovarianceOptions opt;
    opt.bandwidth = 0;
    BandedCovariance cov;
    std::string why;
    const double info = N + 1.0 / (p * p);
    rest.rho.assign(static_cast<size_t>(N), 1.0);
    ASSERT_TRUE(bandedCovariance(problem, chain, {b.data()}, opt, &cov, &why, nullptr, &rest)) << why;
    EXPECT_NEAR(cov.white_tangent(0, 0), 1.0 / info, 1e-12 / info) << N;
    const double standing = (static_cast<double>(N) * N + 1.0 / (p * p)) / (info * info);
    EXPECT_NEAR(cov.tangent(0, 0), standing, 1e-12 * standing) << N;
    if (N >= 100) {
      EXPECT_GT(cov.tangent(0, 0), 0.9) << N;  // about one reading's variance, not 1 / N
    }
    rest.rho.assign(static_cast<size_t>(N), 0.0);
    ASSERT_TRUE(bandedCovariance(problem, chain, {b.data()}, opt, &cov, &why, nullptr, &rest)) << why;
    EXPECT_NEAR(cov.tangent(0, 0), cov.white_tangent(0, 0), 1e-12 / info) << N;
    ASSERT_TRUE(bandedCovariance(problem, chain, {b.data()}, opt, &cov, &why)) << why;
    EXPECT_EQ(cov.tangent(0, 0), cov.white_tangent(0, 0)) << N;
  }
}

}  // namespace
}  // namespace hexapose::commission::detail
