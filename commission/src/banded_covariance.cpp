#include "banded_covariance.hpp"

#include <ceres/crs_matrix.h>
#include <ceres/manifold.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <unordered_map>
#include <unordered_set>

namespace hexapose::commission::detail {
namespace {

using Mat66 = Eigen::Matrix<double, 6, 6>;
using BorderRows = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

bool fail(std::string* why, const std::string& message) {
  if (why != nullptr) *why = message;
  return false;
}

}  // namespace

bool bandedCovariance(ceres::Problem& problem, const std::vector<double*>& chain, const std::vector<double*>& wanted,
                      const BandedCovarianceOptions& options, BandedCovariance* out, std::string* why) {
  const int n = static_cast<int>(chain.size());
  const int bw = options.bandwidth;
  if (n == 0 || bw < 0) return fail(why, "no chain blocks");
  std::unordered_set<const double*> in_chain;
  for (double* x : chain) {
    if (!problem.HasParameterBlock(x) || problem.IsParameterBlockConstant(x) || problem.ParameterBlockSize(x) != 6 ||
        problem.ParameterBlockTangentSize(x) != 6) {
      return fail(why, "a chain block is missing, constant or not of size 6");
    }
    in_chain.insert(x);
  }
  // The border: every other variable block, at its tangent offset after the chain.
  std::vector<double*> all, border;
  problem.GetParameterBlocks(&all);
  std::unordered_map<const double*, int> offset;
  int P = 0;
  for (double* x : all) {
    if (in_chain.count(x) != 0 || problem.IsParameterBlockConstant(x)) continue;
    border.push_back(x);
    offset[x] = P;
    P += problem.ParameterBlockTangentSize(x);
  }
  for (double* x : wanted)
    if (offset.count(x) == 0) return fail(why, "a wanted block is not a variable block of the problem");
  out->ambient.clear();
  out->tangent.resize(0, 0);
  if (P == 0) return true;

  // H = J^T J, accumulated a slice of residual blocks at a time.
  std::vector<Mat66> band(static_cast<size_t>(n) * static_cast<size_t>(bw + 1), Mat66::Zero());
  std::vector<BorderRows> B(static_cast<size_t>(n), BorderRows::Zero(6, P));
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(P, P);
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = chain;
  eo.parameter_blocks.insert(eo.parameter_blocks.end(), border.begin(), border.end());
  eo.apply_loss_function = true;
  eo.num_threads = options.threads;
  std::vector<ceres::ResidualBlockId> residuals;
  problem.GetResidualBlocks(&residuals);
  const int nc = 6 * n;
  const size_t slice = static_cast<size_t>(std::max(options.residuals_per_slice, 1));
  ceres::CRSMatrix J;
  Eigen::MatrixXd gram;
  for (size_t first = 0; first < residuals.size(); first += slice) {
    eo.residual_blocks.assign(residuals.begin() + static_cast<long>(first),
                              residuals.begin() + static_cast<long>(std::min(residuals.size(), first + slice)));
    if (!problem.Evaluate(eo, nullptr, nullptr, nullptr, &J)) return fail(why, "the Jacobian evaluation failed");
    // The rows of one residual block are consecutive and share their columns: their Gram
    // matrix at once (a small dense product), then scattered into the band, B and C.
    for (int r0 = 0; r0 < J.num_rows;) {
      const int width = J.rows[r0 + 1] - J.rows[r0];
      const int* cols = J.cols.data() + J.rows[r0];
      int r1 = r0 + 1;
      while (r1 < J.num_rows && J.rows[r1 + 1] - J.rows[r1] == width &&
             std::equal(cols, cols + width, J.cols.data() + J.rows[r1]))
        ++r1;
      const Eigen::Map<const RowMajorMatrix> rows(J.values.data() + J.rows[r0], r1 - r0, width);
      gram.setZero(width, width);
      gram.selfadjointView<Eigen::Upper>().rankUpdate(rows.transpose());
      for (int a = 0; a < width; ++a) {
        for (int b = a; b < width; ++b) {
          int c1 = cols[a], c2 = cols[b];
          if (c1 > c2) std::swap(c1, c2);
          const double v = gram(a, b);
          if (c2 < nc) {
            const int j1 = c1 / 6, d = c2 / 6 - j1;
            if (d > bw) return fail(why, "a residual reaches further along the chain than the bandwidth");
            Mat66& blk = band[static_cast<size_t>(j1 * (bw + 1) + d)];
            blk(c1 % 6, c2 % 6) += v;
            if (d == 0 && c1 != c2) blk(c2 % 6, c1 % 6) += v;
          } else if (c1 < nc) {
            B[static_cast<size_t>(c1 / 6)](c1 % 6, c2 - nc) += v;
          } else {
            C(c1 - nc, c2 - nc) += v;
            if (c1 != c2) C(c2 - nc, c1 - nc) += v;
          }
        }
      }
      r0 = r1;
    }
  }
  J = ceres::CRSMatrix();

  // Right-looking block Cholesky of the chain, A = U^T U with U_jj^T = L_j; V_j = U^-T B
  // row block by row block; C becomes the Schur complement C - V^T V.
  for (int j = 0; j < n; ++j) {
    Mat66& Ajj = band[static_cast<size_t>(j * (bw + 1))];
    const Eigen::LLT<Mat66> llt(0.5 * (Ajj + Ajj.transpose()));
    if (llt.info() != Eigen::Success) {
      return fail(why, "the information of chain block " + std::to_string(j) + " is not positive definite");
    }
    const auto L = llt.matrixL();
    const int reach = std::min(bw, n - 1 - j);
    for (int d = 1; d <= reach; ++d) L.solveInPlace(band[static_cast<size_t>(j * (bw + 1) + d)]);
    BorderRows& V = B[static_cast<size_t>(j)];
    L.solveInPlace(V);
    for (int d1 = 1; d1 <= reach; ++d1) {
      const Mat66& U1 = band[static_cast<size_t>(j * (bw + 1) + d1)];
      for (int d2 = d1; d2 <= reach; ++d2) {
        band[static_cast<size_t>((j + d1) * (bw + 1) + (d2 - d1))].noalias() -=
            U1.transpose() * band[static_cast<size_t>(j * (bw + 1) + d2)];
      }
      B[static_cast<size_t>(j + d1)].noalias() -= U1.transpose() * V;
    }
    C.noalias() -= V.transpose() * V;
    V.resize(6, 0);
  }

  // Invert the Schur complement with a condition check (scaled to unit diagonal).
  C = (0.5 * (C + C.transpose())).eval();
  Eigen::VectorXd scale(P);
  for (int i = 0; i < P; ++i) {
    if (!(C(i, i) > 0.0)) return fail(why, "the information of border entry " + std::to_string(i) + " is not positive");
    scale[i] = 1.0 / std::sqrt(C(i, i));
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scale.asDiagonal() * C * scale.asDiagonal());
  if (eig.info() != Eigen::Success) return fail(why, "the eigen-decomposition of the Schur complement failed");
  const Eigen::VectorXd& lambda = eig.eigenvalues();
  if (!(lambda[0] > options.min_reciprocal_condition * lambda[P - 1])) {
    return fail(why, "the information matrix is rank deficient (reciprocal condition " +
                         std::to_string(lambda[0] / lambda[P - 1]) + ")");
  }
  const Eigen::MatrixXd cov = scale.asDiagonal() * eig.eigenvectors() * lambda.cwiseInverse().asDiagonal() *
                              eig.eigenvectors().transpose() * scale.asDiagonal();

  int wanted_size = 0;
  for (double* x : wanted) wanted_size += problem.ParameterBlockTangentSize(x);
  out->tangent.resize(wanted_size, wanted_size);
  for (size_t p = 0, row = 0; p < wanted.size(); ++p) {
    const int tp = problem.ParameterBlockTangentSize(wanted[p]);
    for (size_t q = 0, col = 0; q < wanted.size(); ++q) {
      const int tq = problem.ParameterBlockTangentSize(wanted[q]);
      out->tangent.block(static_cast<long>(row), static_cast<long>(col), tp, tq) =
          cov.block(offset[wanted[p]], offset[wanted[q]], tp, tq);
      col += static_cast<size_t>(tq);
    }
    row += static_cast<size_t>(tp);
  }
  for (double* x : wanted) {
    const int t = problem.ParameterBlockTangentSize(x), a = problem.ParameterBlockSize(x);
    const Eigen::MatrixXd tangent = cov.block(offset[x], offset[x], t, t);
    const ceres::Manifold* manifold = problem.GetManifold(x);
    if (manifold == nullptr) {
      out->ambient.push_back(tangent);
      continue;
    }
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> plus(a, t);
    manifold->PlusJacobian(x, plus.data());
    out->ambient.push_back(plus * tangent * plus.transpose());
  }
  return true;
}

}  // namespace hexapose::commission::detail
