#include "banded_covariance.hpp"

#include <ceres/cost_function.h>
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

/// X = U^-1 V in place of V (h.B after factorChain): the back substitution of solveFactored
/// on P columns, a range of them per thread.
void backSubstitute(NormalEquations& h, int threads) {
  const int n = h.n, bw = h.bandwidth, P = h.P;
  auto columns = [&](int, long c0, long c1) {
    const long w = c1 - c0;
    for (int j = n - 1; j >= 0; --j) {
      auto Xj = h.B.block(6L * j, c0, 6, w);
      const int reach = std::min(bw, n - 1 - j);
      for (int d = 1; d <= reach; ++d) Xj.noalias() -= h.a(j, d).lazyProduct(h.B.block(6L * (j + d), c0, 6, w));
      h.a(j, 0).triangularView<Eigen::Lower>().transpose().solveInPlace(Xj);
    }
  };
  forEachPart(P, std::clamp(threads, 1, std::max(1, P / 8)), columns);
}

/// Delta of bandedCovariance's derivation (P x P) for the correlated rows, with h factored and
/// its B turned into X (backSubstitute). The blocks are evaluated in batches, each batch's
/// influences M on `threads` threads; the recursion then runs through the batch in order and
/// the batch's sums are two matrix products. With per-row orders every block's M is kept
/// (rows x blocks x P doubles) and each row's recursion walks its own order.
bool correlatedExcess(const BandedLayout& L, const NormalEquations& h, const CorrelatedRows& c, int threads,
                      Eigen::MatrixXd* delta, std::string* why) {
  const int P = L.P, rows = c.rows;
  const size_t nb = c.blocks.size();
  const size_t entries = nb * static_cast<size_t>(std::max(rows, 0));
  if (rows <= 0 || c.rho.size() != entries || (!c.scale.empty() && c.scale.size() != entries))
    return fail(why, "the correlated rows' rho or scale do not have one entry per block and row");
  if (!c.order.empty()) {
    if (c.order.size() != static_cast<size_t>(rows)) return fail(why, "the correlated rows' order is not one per row");
    for (const std::vector<int>& o : c.order) {
      std::vector<char> seen(nb, 0);
      for (int i : o)
        if (i < 0 || static_cast<size_t>(i) >= nb || seen[static_cast<size_t>(i)]++ != 0)
          return fail(why, "a correlated row's order is not a permutation of the blocks");
      if (o.size() != nb) return fail(why, "a correlated row's order is not a permutation of the blocks");
    }
  }
  std::unordered_map<ceres::ResidualBlockId, int> index;
  for (size_t i = 0; i < L.ids.size(); ++i) index[L.ids[i]] = static_cast<int>(i);
  std::vector<int> which(nb);
  for (size_t i = 0; i < nb; ++i) {
    const auto it = index.find(c.blocks[i]);
    if (it == index.end()) return fail(why, "a correlated residual block is not in the problem");
    which[i] = it->second;
    if (L.residuals[static_cast<size_t>(it->second)].cost->num_residuals() != rows)
      return fail(why, "a correlated residual block does not have the rows' number of residuals");
  }
  std::vector<RowMajorMatrix> plus;
  if (!plusJacobians(L, &plus, why)) return false;

  // M of blocks [b0, b1) into columns (i - b0) rows + k of `out`, on `threads` threads.
  std::vector<std::string> errors(static_cast<size_t>(std::max(threads, 1)));
  auto influences = [&](size_t b0, size_t b1, Eigen::MatrixXd& out) {
    auto part = [&](size_t i0, size_t i1, std::string* error) {
      ResidualEvaluation e;
      RowMajorMatrix Mt(rows, P);
      for (size_t i = i0; i < i1; ++i) {
        const BandedLayout::Residual& res = L.residuals[static_cast<size_t>(which[i])];
        double cost;
        if (!evaluateResidual(L, res, plus, true, &e, &cost, error)) return;
        Mt.setZero();
        for (size_t k = 0; k < res.parameters.size(); ++k) {
          const int slot = res.slot[k];
          if (slot == BandedLayout::kConstant) continue;
          if (slot >= 0) {
            Mt.noalias() -= Eigen::Map<const RowMajorMatrix>(e.tangent_of[k], rows, 6) * h.B.middleRows(6L * slot, 6);
          } else {
            const size_t bb = static_cast<size_t>(-slot - 1);
            Mt.middleCols(L.border_offset[bb], L.border_tangent[bb]) +=
                Eigen::Map<const RowMajorMatrix>(e.tangent_of[k], rows, L.border_tangent[bb]);
          }
        }
        out.middleCols(static_cast<long>(i - b0) * rows, rows) = e.sqrt_rho1 * Mt.transpose();
      }
    };
    forEachPart(static_cast<long>(b1 - b0), std::clamp(threads, 1, static_cast<int>(b1 - b0)),
                [&](int t, long i0, long i1) {
                  part(b0 + static_cast<size_t>(i0), b0 + static_cast<size_t>(i1), &errors[static_cast<size_t>(t)]);
                });
    for (const std::string& e : errors)
      if (!e.empty()) return fail(why, e);
    return true;
  };

  const bool unit = c.scale.empty() && c.white_share + c.correlated_share == 1.0;
  constexpr long kBatch = 3072;                                                       // columns per product
  Eigen::MatrixXd Ms(P, kBatch), Tb(P, kBatch), Mb(unit ? 0 : P, unit ? 0 : kBatch);  // M', t (and M)
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(P, P), D = Eigen::MatrixXd::Zero(P, P), Ds = Eigen::MatrixXd::Zero(P, P);
  long used = 0;
  auto flush = [&]() {
    if (used == 0) return;
    Q.noalias() += Ms.leftCols(used) * Tb.leftCols(used).transpose();
    if (!unit) {
      Ds.selfadjointView<Eigen::Lower>().rankUpdate(Ms.leftCols(used));
      D.selfadjointView<Eigen::Lower>().rankUpdate(Mb.leftCols(used));
    }
    used = 0;
  };
  // One step of row k's recursion with block i's M (column m): t = rho s, s = t + M'.
  auto step = [&](const auto& m, size_t i, int k, double rho, Eigen::Ref<Eigen::VectorXd> state) {
    const double scale = c.scale.empty() ? 1.0 : c.scale[i * static_cast<size_t>(rows) + static_cast<size_t>(k)];
    Ms.col(used) = scale * m;
    if (!unit) Mb.col(used) = m;
    Tb.col(used) = rho * state;
    state = Tb.col(used) + Ms.col(used);
    if (++used == kBatch) flush();
  };
  Eigen::MatrixXd state = Eigen::MatrixXd::Zero(P, rows);  // s_{i-1} per row
  if (c.order.empty()) {
    const size_t batch = static_cast<size_t>(kBatch / rows);
    Eigen::MatrixXd M(P, static_cast<long>(batch) * rows);
    for (size_t b0 = 0; b0 < nb; b0 += batch) {
      const size_t b1 = std::min(nb, b0 + batch);
      if (!influences(b0, b1, M)) return false;
      for (size_t i = b0; i < b1; ++i)
        for (int k = 0; k < rows; ++k) {
          const double rho = i == 0 ? 0.0 : c.rho[i * static_cast<size_t>(rows) + static_cast<size_t>(k)];
          step(M.col(static_cast<long>(i - b0) * rows + k), i, k, rho, state.col(k));
        }
    }
  } else {
    Eigen::MatrixXd M(P, static_cast<long>(nb) * rows);
    if (!influences(0, nb, M)) return false;
    for (int k = 0; k < rows; ++k)
      for (size_t q = 0; q < nb; ++q) {
        const size_t i = static_cast<size_t>(c.order[static_cast<size_t>(k)][q]);
        const double rho = q == 0 ? 0.0 : c.rho[q * static_cast<size_t>(rows) + static_cast<size_t>(k)];
        step(M.col(static_cast<long>(i) * rows + k), i, k, rho, state.col(k));
      }
  }
  flush();
  Eigen::MatrixXd& d = *delta;
  d = c.correlated_share * (Q + Q.transpose());
  if (!unit) {
    const Eigen::MatrixXd ds = Ds.selfadjointView<Eigen::Lower>(), d0 = D.selfadjointView<Eigen::Lower>();
    d += (c.white_share + c.correlated_share) * ds - d0;
  }
  return d.allFinite() || fail(why, "the correlated rows' covariance is not finite");
}

}  // namespace

bool bandedCovariance(ceres::Problem& problem, const std::vector<double*>& chain, const std::vector<double*>& wanted,
                      const BandedCovarianceOptions& options, BandedCovariance* out, std::string* why,
                      NormalEquations* information, const CorrelatedRows* correlated) {
  BandedLayout layout;
  if (!makeBandedLayout(problem, chain, options.bandwidth, options.threads, &layout, why)) return false;
  std::unordered_map<const double*, int> offset;
  for (size_t b = 0; b < layout.border.size(); ++b) offset[layout.border[b]] = layout.border_offset[b];
  for (double* x : wanted)
    if (offset.count(x) == 0) return fail(why, "a wanted block is not a variable block of the problem");
  out->ambient.clear();
  out->tangent.resize(0, 0);
  out->white_ambient.clear();
  out->white_tangent.resize(0, 0);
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
  const Eigen::MatrixXd white = scale.asDiagonal() * eig.eigenvectors() * lambda.cwiseInverse().asDiagonal() *
                                eig.eigenvectors().transpose() * scale.asDiagonal();
  Eigen::MatrixXd sandwich;
  if (correlated != nullptr) {
    backSubstitute(h, options.threads);
    Eigen::MatrixXd delta;
    if (!correlatedExcess(layout, h, *correlated, options.threads, &delta, why)) return false;
    sandwich = white + white * delta * white;
    sandwich = (0.5 * (sandwich + sandwich.transpose())).eval();
  }

  int wanted_size = 0;
  for (double* x : wanted) wanted_size += problem.ParameterBlockTangentSize(x);
  auto extract = [&](const Eigen::MatrixXd& cov, Eigen::MatrixXd* tangent_out, std::vector<Eigen::MatrixXd>* ambient) {
    Eigen::MatrixXd& joint = *tangent_out;
    joint.resize(wanted_size, wanted_size);
    for (size_t p = 0, row = 0; p < wanted.size(); ++p) {
      const int tp = problem.ParameterBlockTangentSize(wanted[p]);
      for (size_t q = 0, col = 0; q < wanted.size(); ++q) {
        const int tq = problem.ParameterBlockTangentSize(wanted[q]);
        joint.block(static_cast<long>(row), static_cast<long>(col), tp, tq) =
            cov.block(offset[wanted[p]], offset[wanted[q]], tp, tq);
        col += static_cast<size_t>(tq);
      }
      row += static_cast<size_t>(tp);
    }
    ambient->clear();
    for (double* x : wanted) {
      const int t = problem.ParameterBlockTangentSize(x), a = problem.ParameterBlockSize(x);
      const Eigen::MatrixXd tangent = cov.block(offset[x], offset[x], t, t);
      const ceres::Manifold* manifold = problem.GetManifold(x);
      if (manifold == nullptr) {
        ambient->push_back(tangent);
        continue;
      }
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> plus(a, t);
      manifold->PlusJacobian(x, plus.data());
      ambient->push_back(plus * tangent * plus.transpose());
    }
  };
  extract(white, &out->white_tangent, &out->white_ambient);
  if (correlated != nullptr) {
    extract(sandwich, &out->tangent, &out->ambient);
  } else {
    out->tangent = out->white_tangent;
    out->ambient = out->white_ambient;
  }
  return true;
}

}  // namespace hexapose::commission::detail
