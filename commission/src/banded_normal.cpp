#include "banded_normal.hpp"

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <thread>
#include <unordered_map>
#include <unordered_set>

namespace hexapose::commission::detail {
namespace {

bool fail(std::string* why, const std::string& message) {
  if (why != nullptr) *why = message;
  return false;
}

using Map66 = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>;
using MapRows = Eigen::Map<const RowMajorMatrix>;

/// One thread's share of H: the band, B and the chain's gradient rows it owns are written in
/// place (its residuals reach only its rows); C, the border's gradient and the cost are its own.
struct Sink {
  NormalEquations* h = nullptr;
  const Eigen::VectorXd* step = nullptr;  ///< set: accumulate the model decrease along it instead of H
  double model = 0.0;
  Eigen::MatrixXd C;
  Eigen::VectorXd g_border;
  double cost = 0.0;
  std::string error;
};

using Scratch = ResidualEvaluation;

/// r^T J per column and the Corrector of Ceres (internal/ceres/corrector.cc): with
/// D = 1 + 2 |r|^2 rho'' / rho', alpha = 1 - sqrt(D): r <- sqrt(rho') / (1 - alpha) r and
/// J <- sqrt(rho') (I - alpha r r^T / |r|^2) J (the Jacobian first, with the raw r).
void correctJacobian(int m, int cols, const double* r, double sqrt_rho1, double alpha_sq_norm, double* J) {
  if (alpha_sq_norm == 0.0) {
    for (int i = 0; i < m * cols; ++i) J[i] *= sqrt_rho1;
    return;
  }
  for (int c = 0; c < cols; ++c) {
    double rtj = 0.0;
    for (int i = 0; i < m; ++i) rtj += r[i] * J[i * cols + c];
    for (int i = 0; i < m; ++i) J[i * cols + c] = sqrt_rho1 * (J[i * cols + c] - alpha_sq_norm * r[i] * rtj);
  }
}

/// C gets the upper block of each border pair (the lower triangle is mirrored at the end).
template <class Lhs, class Rhs>
void addBorderPair(Eigen::MatrixXd& C, int o1, int t1, int o2, int t2, const Lhs& J1, const Rhs& J2) {
  if (o1 < o2) {
    C.block(o1, o2, t1, t2).noalias() += J1.transpose().lazyProduct(J2);
  } else {
    C.block(o2, o1, t2, t1).noalias() += J2.transpose().lazyProduct(J1);
  }
}

/// One residual block of 6 rows (every residual of the identification): fixed-size products,
/// the chain's 6x6 blocks unrolled, the border's through lazy (coefficient) products.
void addSix(const BandedLayout& L, const BandedLayout::Residual& res, const double* const* J, const double* r_data,
            NormalEquations& h, Sink& sink) {
  using Map6 = Eigen::Map<const Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>>;
  const Eigen::Map<const Eigen::Matrix<double, 6, 1>> r(r_data);
  const size_t np = res.parameters.size();
  for (size_t k1 = 0; k1 < np; ++k1) {
    const int s1 = res.slot[k1];
    if (s1 == BandedLayout::kConstant) continue;
    if (s1 >= 0) {
      const Map66 J1(J[k1]);
      h.g.segment<6>(6 * s1).noalias() += J1.transpose() * r;
      h.a(s1, 0).noalias() += J1.transpose() * J1;
      for (size_t k2 = k1 + 1; k2 < np; ++k2) {
        const int s2 = res.slot[k2];
        if (s2 == BandedLayout::kConstant) continue;
        if (s2 >= 0) {
          const Map66 J2(J[k2]);
          if (s1 < s2) {
            h.a(s1, s2 - s1).noalias() += J1.transpose() * J2;
          } else {
            h.a(s2, s1 - s2).noalias() += J2.transpose() * J1;
          }
        } else {
          const int b = -s2 - 1;
          const int t = L.border_tangent[static_cast<size_t>(b)];
          h.B.block(6 * s1, L.border_offset[static_cast<size_t>(b)], 6, t).noalias() +=
              J1.transpose().lazyProduct(Map6(J[k2], 6, t));
        }
      }
      continue;
    }
    const int b1 = -s1 - 1;
    const int t1 = L.border_tangent[static_cast<size_t>(b1)], o1 = L.border_offset[static_cast<size_t>(b1)];
    const Map6 J1(J[k1], 6, t1);
    sink.g_border.segment(o1, t1).noalias() += J1.transpose().lazyProduct(r);
    sink.C.block(o1, o1, t1, t1).noalias() += J1.transpose().lazyProduct(J1);
    for (size_t k2 = k1 + 1; k2 < np; ++k2) {
      const int s2 = res.slot[k2];
      if (s2 == BandedLayout::kConstant) continue;
      if (s2 >= 0) {
        h.B.block(6 * s2, o1, 6, t1).noalias() += Map66(J[k2]).transpose().lazyProduct(J1);
      } else {
        const int b2 = -s2 - 1;
        const int t2 = L.border_tangent[static_cast<size_t>(b2)], o2 = L.border_offset[static_cast<size_t>(b2)];
        addBorderPair(sink.C, o1, t1, o2, t2, J1, Map6(J[k2], 6, t2));
      }
    }
  }
}

/// Any number of rows m.
void addGeneral(const BandedLayout& L, const BandedLayout::Residual& res, int m, const double* const* J,
                const double* r_data, NormalEquations& h, Sink& sink) {
  const Eigen::Map<const Eigen::VectorXd> r(r_data, m);
  const size_t np = res.parameters.size();
  auto cols = [&](size_t k) {
    const int s = res.slot[k];
    return s >= 0 ? 6 : L.border_tangent[static_cast<size_t>(-s - 1)];
  };
  for (size_t k1 = 0; k1 < np; ++k1) {
    const int s1 = res.slot[k1];
    if (s1 == BandedLayout::kConstant) continue;
    const MapRows J1(J[k1], m, cols(k1));
    if (s1 >= 0) {
      h.g.segment<6>(6 * s1).noalias() += J1.transpose() * r;
      h.a(s1, 0).noalias() += J1.transpose() * J1;
    } else {
      const int b1 = -s1 - 1, o1 = L.border_offset[static_cast<size_t>(b1)];
      sink.g_border.segment(o1, J1.cols()).noalias() += J1.transpose() * r;
      sink.C.block(o1, o1, J1.cols(), J1.cols()).noalias() += J1.transpose() * J1;
    }
    for (size_t k2 = k1 + 1; k2 < np; ++k2) {
      const int s2 = res.slot[k2];
      if (s2 == BandedLayout::kConstant) continue;
      const MapRows J2(J[k2], m, cols(k2));
      if (s1 >= 0 && s2 >= 0) {
        if (s1 < s2) {
          h.a(s1, s2 - s1).noalias() += J1.transpose() * J2;
        } else {
          h.a(s2, s1 - s2).noalias() += J2.transpose() * J1;
        }
      } else if (s1 >= 0) {
        h.B.block(6 * s1, L.border_offset[static_cast<size_t>(-s2 - 1)], 6, J2.cols()).noalias() += J1.transpose() * J2;
      } else if (s2 >= 0) {
        h.B.block(6 * s2, L.border_offset[static_cast<size_t>(-s1 - 1)], 6, J1.cols()).noalias() += J2.transpose() * J1;
      } else {
        addBorderPair(sink.C, L.border_offset[static_cast<size_t>(-s1 - 1)], static_cast<int>(J1.cols()),
                      L.border_offset[static_cast<size_t>(-s2 - 1)], static_cast<int>(J2.cols()), J1, J2);
      }
    }
  }
}

}  // namespace

bool evaluateResidual(const BandedLayout& L, const BandedLayout::Residual& res, const std::vector<RowMajorMatrix>& plus,
                      bool want_jacobian, ResidualEvaluation* scratch, double* cost, std::string* why) {
  ResidualEvaluation& s = *scratch;
  const int m = res.cost->num_residuals();
  const std::vector<int32_t>& sizes = res.cost->parameter_block_sizes();
  const size_t np = res.parameters.size();
  s.r.resize(static_cast<size_t>(m));
  if (s.ambient.size() < np) {
    s.ambient.resize(np);
    s.tangent.resize(np);
  }
  s.jacobians.assign(np, nullptr);
  s.tangent_of.assign(np, nullptr);
  if (want_jacobian) {
    for (size_t k = 0; k < np; ++k) {
      if (res.slot[k] == BandedLayout::kConstant) continue;
      s.ambient[k].resize(static_cast<size_t>(m) * static_cast<size_t>(sizes[k]));
      s.jacobians[k] = s.ambient[k].data();
    }
  }
  if (!res.cost->Evaluate(res.parameters.data(), s.r.data(), want_jacobian ? s.jacobians.data() : nullptr))
    return fail(why, "a cost function failed to evaluate");
  Eigen::Map<Eigen::VectorXd> r(s.r.data(), m);
  const double sq = r.squaredNorm();
  if (!std::isfinite(sq)) return fail(why, "a residual is not finite");
  double sqrt_rho1 = 1.0, alpha_sq_norm = 0.0, residual_scaling = 1.0;
  if (res.loss != nullptr) {
    double rho[3];
    res.loss->Evaluate(sq, rho);
    *cost = 0.5 * rho[0];
    sqrt_rho1 = std::sqrt(rho[1]);
    residual_scaling = sqrt_rho1;
    if (sq > 0.0 && rho[2] > 0.0) {
      const double alpha = 1.0 - std::sqrt(1.0 + 2.0 * sq * rho[2] / rho[1]);
      residual_scaling = sqrt_rho1 / (1.0 - alpha);
      alpha_sq_norm = alpha / sq;
    }
  } else {
    *cost = 0.5 * sq;
  }
  s.sqrt_rho1 = sqrt_rho1;
  if (!want_jacobian) return true;

  // Tangent Jacobians (border blocks through their manifold), corrected for the loss.
  for (size_t k = 0; k < np; ++k) {
    const int slot = res.slot[k];
    if (slot == BandedLayout::kConstant) continue;
    int cols = sizes[k];
    double* J = s.ambient[k].data();
    if (slot < 0) {
      const int b = -slot - 1;
      if (L.border_manifold[static_cast<size_t>(b)] != nullptr) {
        cols = L.border_tangent[static_cast<size_t>(b)];
        s.tangent[k].resize(static_cast<size_t>(m) * static_cast<size_t>(cols));
        Eigen::Map<RowMajorMatrix>(s.tangent[k].data(), m, cols).noalias() =
            MapRows(J, m, sizes[k]) * plus[static_cast<size_t>(b)];
        J = s.tangent[k].data();
      }
    }
    if (res.loss != nullptr) correctJacobian(m, cols, s.r.data(), sqrt_rho1, alpha_sq_norm, J);
    s.tangent_of[k] = J;
  }
  if (res.loss != nullptr) r *= residual_scaling;
  return true;
}

namespace {

/// Evaluates residual block `res` (with the tangent Jacobians when `sink.h` is set) and adds
/// it to the sink. `plus[b]`: border block b's PlusJacobian at the current values (ambient x
/// tangent, row-major), empty without a manifold.
bool addResidual(const BandedLayout& L, const BandedLayout::Residual& res, const std::vector<RowMajorMatrix>& plus,
                 Scratch& s, Sink& sink) {
  const int m = res.cost->num_residuals();
  const size_t np = res.parameters.size();
  const bool want_jacobian = sink.h != nullptr || sink.step != nullptr;
  double cost = 0.0;
  if (!evaluateResidual(L, res, plus, want_jacobian, &s, &cost, &sink.error)) return false;
  sink.cost += cost;
  if (!want_jacobian) return true;
  Eigen::Map<Eigen::VectorXd> r(s.r.data(), m);

  if (sink.step != nullptr) {
    // -(J dx).(r + J dx / 2) of this residual (Ceres' model cost change).
    Eigen::VectorXd u = Eigen::VectorXd::Zero(m);
    for (size_t k = 0; k < np; ++k) {
      const int slot = res.slot[k];
      if (slot == BandedLayout::kConstant) continue;
      const long first = slot >= 0 ? 6L * slot : 6L * L.n() + L.border_offset[static_cast<size_t>(-slot - 1)];
      const int cols = slot >= 0 ? 6 : L.border_tangent[static_cast<size_t>(-slot - 1)];
      u.noalias() += MapRows(s.tangent_of[k], m, cols) * sink.step->segment(first, cols);
    }
    sink.model -= u.dot(r + 0.5 * u);
    return true;
  }
  NormalEquations& h = *sink.h;
  if (m == 6) {
    addSix(L, res, s.tangent_of.data(), r.data(), h, sink);
    return true;
  }
  addGeneral(L, res, m, s.tangent_of.data(), r.data(), h, sink);
  return true;
}

}  // namespace

bool makeBandedLayout(const ceres::Problem& problem, const std::vector<double*>& chain, int bandwidth, int threads,
                      BandedLayout* layout, std::string* why) {
  BandedLayout& L = *layout;
  L = BandedLayout{};
  L.bandwidth = bandwidth;
  L.chain = chain;
  const int n = static_cast<int>(chain.size());
  if (n == 0 || bandwidth < 0) return fail(why, "no chain blocks");
  std::unordered_map<const double*, int> slot;
  for (int j = 0; j < n; ++j) {
    double* x = chain[static_cast<size_t>(j)];
    if (!problem.HasParameterBlock(x) || problem.IsParameterBlockConstant(x) || problem.ParameterBlockSize(x) != 6 ||
        problem.HasManifold(x)) {
      return fail(why, "a chain block is missing, constant, not of size 6 or has a manifold");
    }
    if (!slot.emplace(x, j).second) return fail(why, "a chain block is listed twice");
  }
  std::vector<double*> all;
  problem.GetParameterBlocks(&all);
  for (double* x : all) {
    if (slot.count(x) != 0) continue;
    if (problem.IsParameterBlockConstant(x)) {
      slot[x] = BandedLayout::kConstant;
      continue;
    }
    const int b = static_cast<int>(L.border.size());
    slot[x] = -(b + 1);
    L.border.push_back(x);
    L.border_offset.push_back(L.P);
    L.border_ambient.push_back(problem.ParameterBlockSize(x));
    L.border_tangent.push_back(problem.ParameterBlockTangentSize(x));
    L.border_manifold.push_back(problem.GetManifold(x));
    L.P += L.border_tangent.back();
  }
  std::vector<ceres::ResidualBlockId> ids;
  problem.GetResidualBlocks(&ids);
  L.residuals.resize(ids.size());
  L.ids = ids;
  std::vector<int> hi(ids.size(), -1);
  for (size_t i = 0; i < ids.size(); ++i) {
    BandedLayout::Residual& res = L.residuals[i];
    res.cost = problem.GetCostFunctionForResidualBlock(ids[i]);
    res.loss = problem.GetLossFunctionForResidualBlock(ids[i]);
    problem.GetParameterBlocksForResidualBlock(ids[i], &res.parameters);
    for (double* x : res.parameters) {
      const int s = slot.at(x);
      res.slot.push_back(s);
      if (s >= 0) {
        res.lo = res.lo < 0 ? s : std::min(res.lo, s);
        hi[i] = std::max(hi[i], s);
      }
    }
    if (res.lo >= 0 && hi[i] - res.lo > bandwidth)
      return fail(why, "a residual reaches further along the chain than the bandwidth");
  }
  // Threads own contiguous chain ranges; a residual reaching two ranges (or none) runs alone.
  const int T = std::clamp(threads, 1, std::max(1, n / std::max(4 * (bandwidth + 1), 1)));
  L.groups.assign(static_cast<size_t>(T) + 1, {});
  for (size_t i = 0; i < ids.size(); ++i) {
    const int lo = L.residuals[i].lo;
    int group = T;
    if (lo >= 0) {
      const int t = static_cast<int>(static_cast<long>(lo) * T / n);
      const long end = static_cast<long>(t + 1) * n / T;  // first row of the next range
      if (hi[i] < end) group = t;
    }
    L.groups[static_cast<size_t>(group)].push_back(static_cast<int>(i));
  }
  return true;
}

void NormalEquations::resize(int n_, int bandwidth_, int P_) {
  n = n_, bandwidth = bandwidth_, P = P_;
  band.resize(static_cast<size_t>(n) * static_cast<size_t>(bandwidth + 1));
  B.resize(6L * n, P);
  C.resize(P, P);
  g.resize(6L * n + P);
}

void NormalEquations::setZero() {
  for (Mat66& m : band) m.setZero();
  B.setZero();
  C.setZero();
  g.setZero();
  cost = 0.0;
}

void NormalEquations::multiply(const Eigen::VectorXd& x, Eigen::VectorXd* y_out) const {
  Eigen::VectorXd& y = *y_out;
  y.setZero(6L * n + P);
  const auto xb = x.tail(P);
  for (int j = 0; j < n; ++j) {
    const int reach = std::min(bandwidth, n - 1 - j);
    y.segment<6>(6 * j).noalias() += a(j, 0) * x.segment<6>(6 * j);
    for (int d = 1; d <= reach; ++d) {
      y.segment<6>(6 * j).noalias() += a(j, d) * x.segment<6>(6 * (j + d));
      y.segment<6>(6 * (j + d)).noalias() += a(j, d).transpose() * x.segment<6>(6 * j);
    }
  }
  if (P == 0) return;
  y.head(6L * n).noalias() += B * xb;
  y.tail(P).noalias() += B.transpose() * x.head(6L * n);
  y.tail(P).noalias() += C * xb;
}

Eigen::VectorXd NormalEquations::diagonal() const {
  Eigen::VectorXd d(6L * n + P);
  for (int j = 0; j < n; ++j) d.segment<6>(6 * j) = a(j, 0).diagonal();
  d.tail(P) = C.diagonal();
  return d;
}

namespace {

/// Runs every residual block into per-thread sinks (the last group alone, into the first sink).
bool runResiduals(const BandedLayout& L, int threads, const std::vector<RowMajorMatrix>& plus, std::vector<Sink>& sinks,
                  std::string* why) {
  const size_t T = L.groups.size() - 1;
  auto run = [&](const std::vector<int>& group, Sink& sink) {
    Scratch scratch;
    for (int i : group)
      if (!addResidual(L, L.residuals[static_cast<size_t>(i)], plus, scratch, sink)) return;
  };
  if (threads > 1 && T > 1) {
    std::vector<std::thread> pool;
    for (size_t t = 1; t < T; ++t) pool.emplace_back(run, std::cref(L.groups[t]), std::ref(sinks[t]));
    run(L.groups[0], sinks[0]);
    for (std::thread& th : pool) th.join();
  } else {
    for (size_t t = 0; t < T; ++t) run(L.groups[t], sinks[t]);
  }
  for (const Sink& sink : sinks)
    if (!sink.error.empty()) return fail(why, sink.error);
  run(L.groups[T], sinks[0]);
  if (!sinks[0].error.empty()) return fail(why, sinks[0].error);
  return true;
}

}  // namespace

bool plusJacobians(const BandedLayout& L, std::vector<RowMajorMatrix>* plus, std::string* why) {
  plus->assign(L.border.size(), RowMajorMatrix());
  for (size_t b = 0; b < L.border.size(); ++b) {
    const ceres::Manifold* manifold = L.border_manifold[b];
    if (manifold == nullptr) continue;
    (*plus)[b].resize(L.border_ambient[b], L.border_tangent[b]);
    if (!manifold->PlusJacobian(L.border[b], (*plus)[b].data())) return fail(why, "a manifold's PlusJacobian failed");
  }
  return true;
}

bool modelDecrease(const BandedLayout& L, int threads, const Eigen::VectorXd& step, double* model, std::string* why) {
  std::vector<RowMajorMatrix> plus;
  if (!plusJacobians(L, &plus, why)) return false;
  std::vector<Sink> sinks(L.groups.size() - 1);
  for (Sink& sink : sinks) sink.step = &step;
  if (!runResiduals(L, threads, plus, sinks, why)) return false;
  *model = 0.0;
  for (const Sink& sink : sinks) *model += sink.model;
  return std::isfinite(*model) || fail(why, "the model decrease is not finite");
}

bool evaluateBanded(const BandedLayout& L, int threads, NormalEquations* out, double* cost, std::string* why) {
  std::vector<RowMajorMatrix> plus;
  if (out != nullptr) {
    out->resize(L.n(), L.bandwidth, L.P);
    out->setZero();
    if (!plusJacobians(L, &plus, why)) return false;
  }
  std::vector<Sink> sinks(L.groups.size() - 1);
  for (Sink& sink : sinks) {
    sink.h = out;
    if (out != nullptr) {
      sink.C.setZero(L.P, L.P);
      sink.g_border.setZero(L.P);
    }
  }
  if (!runResiduals(L, threads, plus, sinks, why)) return false;
  double total = 0.0;
  for (const Sink& sink : sinks) total += sink.cost;
  if (!std::isfinite(total)) return fail(why, "the cost is not finite");
  if (cost != nullptr) *cost = total;
  if (out == nullptr) return true;
  out->cost = total;
  for (const Sink& sink : sinks) {
    out->C += sink.C;
    out->g.tail(L.P) += sink.g_border;
  }
  out->C.triangularView<Eigen::StrictlyLower>() = out->C.transpose().eval();  // no aliasing (debug check)
  if (!out->g.allFinite() || !out->diagonal().allFinite()) return fail(why, "a Jacobian entry is not finite");
  return true;
}

bool factorChain(NormalEquations* hp, int threads, std::string* why, double* min_pivot_ratio) {
  NormalEquations& h = *hp;
  const int n = h.n, bw = h.bandwidth, P = h.P;
  // The band: A = U^T U, row block by row block (U_jj = L_j^T stored as L_j).
  double worst = std::numeric_limits<double>::infinity();
  for (int j = 0; j < n; ++j) {
    Mat66& Ajj = h.a(j, 0);
    const Eigen::Matrix<double, 6, 1> diag = Ajj.diagonal();
    const Eigen::LLT<Mat66> llt(Ajj);  // reads the lower triangle
    if (llt.info() != Eigen::Success) {
      return fail(why, "the information of chain block " + std::to_string(j) + " is not positive definite");
    }
    Ajj = llt.matrixL();
    for (int k = 0; k < 6; ++k) worst = std::min(worst, Ajj(k, k) * Ajj(k, k) / diag[k]);
    const auto L = Ajj.triangularView<Eigen::Lower>();
    const int reach = std::min(bw, n - 1 - j);
    for (int d = 1; d <= reach; ++d) L.solveInPlace(h.a(j, d));
    for (int d1 = 1; d1 <= reach; ++d1) {
      const Mat66& U1 = h.a(j, d1);
      for (int d2 = d1; d2 <= reach; ++d2) h.a(j + d1, d2 - d1).noalias() -= U1.transpose() * h.a(j, d2);
    }
  }
  if (min_pivot_ratio != nullptr) *min_pivot_ratio = worst;
  if (P == 0) return true;
  // The border, a range of its columns per thread: U^T V = B (B becomes V); then, once every
  // column is done (the product reads B's rows whole), C(:, cols) -= V^T V(:, cols).
  auto substitute = [&](int, long c0, long c1) {
    const long w = c1 - c0;
    for (int j = 0; j < n; ++j) {
      auto V = h.B.block(6L * j, c0, 6, w);
      h.a(j, 0).triangularView<Eigen::Lower>().solveInPlace(V);
      const int reach = std::min(bw, n - 1 - j);
      for (int d = 1; d <= reach; ++d)
        h.B.block(6L * (j + d), c0, 6, w).noalias() -= h.a(j, d).transpose().lazyProduct(V);
    }
  };
  auto schur = [&](int, long c0, long c1) {
    h.C.middleCols(c0, c1 - c0).noalias() -= h.B.transpose() * h.B.middleCols(c0, c1 - c0);
  };
  const int T = std::clamp(threads, 1, std::max(1, P / 8));
  forEachPart(P, T, substitute);
  forEachPart(P, T, schur);
  return true;
}

void solveFactored(const NormalEquations& h, const Eigen::LLT<Eigen::MatrixXd>& schur, const Eigen::VectorXd& b,
                   Eigen::VectorXd* x_out) {
  const int n = h.n, bw = h.bandwidth;
  Eigen::VectorXd& x = *x_out;
  x = b;
  // U^T y = b_chain (U^T block lower-banded: diagonal blocks L_j, below them U_{j,j+d}^T).
  for (int j = 0; j < n; ++j) {
    auto yj = x.segment<6>(6 * j);
    h.a(j, 0).triangularView<Eigen::Lower>().solveInPlace(yj);
    const int reach = std::min(bw, n - 1 - j);
    for (int d = 1; d <= reach; ++d) x.segment<6>(6 * (j + d)).noalias() -= h.a(j, d).transpose() * yj;
  }
  if (h.P > 0) {
    x.tail(h.P).noalias() -= h.B.transpose() * x.head(6L * n);
    x.tail(h.P) = schur.solve(x.tail(h.P));
    x.head(6L * n).noalias() -= h.B * x.tail(h.P);
  }
  // U x = y - V x_border.
  for (int j = n - 1; j >= 0; --j) {
    auto xj = x.segment<6>(6 * j);
    const int reach = std::min(bw, n - 1 - j);
    for (int d = 1; d <= reach; ++d) xj.noalias() -= h.a(j, d) * x.segment<6>(6 * (j + d));
    h.a(j, 0).triangularView<Eigen::Lower>().transpose().solveInPlace(xj);
  }
}

double scaledReciprocalCondition(const Eigen::MatrixXd& S, int* entry) {
  const long P = S.rows();
  if (P == 0) return 1.0;
  Eigen::VectorXd scale(P);
  for (long i = 0; i < P; ++i) {
    if (!(S(i, i) > 0.0)) {
      if (entry != nullptr) *entry = static_cast<int>(i);
      return -1.0;
    }
    scale[i] = 1.0 / std::sqrt(S(i, i));
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scale.asDiagonal() * S * scale.asDiagonal(),
                                                           Eigen::EigenvaluesOnly);
  if (eig.info() != Eigen::Success) return 0.0;
  const Eigen::VectorXd& lambda = eig.eigenvalues();
  return lambda[0] / lambda[P - 1];
}

}  // namespace hexapose::commission::detail
