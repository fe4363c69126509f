#include "banded_covariance.hpp"

#include <ceres/manifold.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <unordered_map>

#include "banded_normal.hpp"

namespace hexapose::commission::detail {
namespace {

bool fail(std::string* why, const std::string& message) {
  if (why != nullptr) *why = message;
  return false;
}

}  // namespace

bool bandedCovariance(ceres::Problem& problem, const std::vector<double*>& chain, const std::vector<double*>& wanted,
                      const BandedCovarianceOptions& options, BandedCovariance* out, std::string* why,
                      NormalEquations* information) {
  BandedLayout layout;
  if (!makeBandedLayout(problem, chain, options.bandwidth, options.threads, &layout, why)) return false;
  std::unordered_map<const double*, int> offset;
  for (size_t b = 0; b < layout.border.size(); ++b) offset[layout.border[b]] = layout.border_offset[b];
  for (double* x : wanted)
    if (offset.count(x) == 0) return fail(why, "a wanted block is not a variable block of the problem");
  out->ambient.clear();
  out->tangent.resize(0, 0);
  const int P = layout.P;
  if (P == 0) return true;

  NormalEquations own;
  NormalEquations& h = information != nullptr ? *information : own;
  if (information != nullptr) {
    if (h.n != layout.n() || h.bandwidth != layout.bandwidth || h.P != P)
      return fail(why, "the given information does not have the problem's layout");
  } else if (!evaluateBanded(layout, options.threads, &h, nullptr, why)) {
    return false;
  }
  if (!factorChain(&h, options.threads, why)) return false;
  const Eigen::MatrixXd& C = h.C;  // the Schur complement of the border

  // Invert the Schur complement with a condition check (scaled to unit diagonal).
  int entry = -1;
  const double rcond = scaledReciprocalCondition(C, &entry);
  if (entry >= 0) return fail(why, "the information of border entry " + std::to_string(entry) + " is not positive");
  if (!(rcond > options.min_reciprocal_condition)) {
    return fail(why, "the information matrix is rank deficient (reciprocal condition " + std::to_string(rcond) + ")");
  }
  Eigen::VectorXd scale(P);
  for (int i = 0; i < P; ++i) scale[i] = 1.0 / std::sqrt(C(i, i));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scale.asDiagonal() * C * scale.asDiagonal());
  if (eig.info() != Eigen::Success) return fail(why, "the eigen-decomposition of the Schur complement failed");
  const Eigen::VectorXd& lambda = eig.eigenvalues();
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
