#include "hexapose/kinematics/forward.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hexapose/core/option_checks.hpp"
#include "hexapose/lie/so3.hpp"

namespace hexapose {

bool FkOptions::isValid(std::string* why) const {
  return HEXAPOSE_OPTION_POSITIVE(residual_tolerance) && HEXAPOSE_OPTION_AT_LEAST(max_iterations, 1) &&
         HEXAPOSE_OPTION_IN_RANGE(singular_rcond, 0.0, 1.0, "in [0, 1)") &&
         HEXAPOSE_OPTION_POSITIVE(max_step_position) && HEXAPOSE_OPTION_POSITIVE(max_step_rotation);
}

namespace {

// The 6x6 LU with partial pivoting of the Newton step, written out for the fixed size (row
// major, in place) and fused with the solve; Eigen's PartialPivLU<Mat66> and its rcond()
// estimator were the larger part of a solve's time (fk-bench, issue 3). The fixed-count loops
// in this file carry `#pragma GCC unroll 6`: -O2 does not unroll them fully by itself, and
// unrolled they make a tracking solve ~30 % faster.
struct Lu6 {
  double a[6][6];          // L (unit, below the diagonal) and U
  double inv_pivot[6];     // 1 / U_ii
  int perm[6];             // row i of the factorised matrix is row perm[i] of J
  double norm1 = 0.0;      // 1-norm of J
  double min_pivot = 0.0;  // min / max |U_ii|: the cheap singularity screen
  double max_pivot = 0.0;

  // |M|_1, the largest column sum of |M_ij|. It runs in every Newton iteration: as a plain
  // function it is as fast as the loops written out at both uses (fk-bench, same run), while
  // forcing it inline ([[gnu::always_inline]]) made every solve ~25 % slower.
  static double norm1Of(const double (&M)[6][6]) noexcept {
    double norm = 0.0;
#pragma GCC unroll 6
    for (int j = 0; j < 6; ++j) {
      double s = 0.0;
#pragma GCC unroll 6
      for (int i = 0; i < 6; ++i) s += std::abs(M[i][j]);
      norm = std::max(norm, s);
    }
    return norm;
  }

  // Factorises J and overwrites b with the solution x of J x = b.
  void factorSolve(const double (&J)[6][6], double (&b)[6]) noexcept {
    norm1 = norm1Of(J);
#pragma GCC unroll 6
    for (int i = 0; i < 6; ++i) {
      perm[i] = i;
#pragma GCC unroll 6
      for (int j = 0; j < 6; ++j) a[i][j] = J[i][j];
    }
    min_pivot = std::numeric_limits<double>::infinity();
    max_pivot = 0.0;
#pragma GCC unroll 6
    for (int c = 0; c < 6; ++c) {
      int p = c;
      double best = std::abs(a[c][c]);
#pragma GCC unroll 6
      for (int i = c + 1; i < 6; ++i) {
        const double v = std::abs(a[i][c]);
        if (v > best) {
          best = v;
          p = i;
        }
      }
      if (p != c) {
#pragma GCC unroll 6
        for (int j = 0; j < 6; ++j) std::swap(a[c][j], a[p][j]);
        std::swap(perm[c], perm[p]);
        std::swap(b[c], b[p]);
      }
      min_pivot = std::min(min_pivot, best);
      max_pivot = std::max(max_pivot, best);
      const double inv = best > 0.0 ? 1.0 / a[c][c] : 0.0;
      inv_pivot[c] = inv;
#pragma GCC unroll 6
      for (int i = c + 1; i < 6; ++i) {
        const double f = a[i][c] * inv;
        a[i][c] = f;
#pragma GCC unroll 6
        for (int j = c + 1; j < 6; ++j) a[i][j] -= f * a[c][j];
        b[i] -= f * b[c];
      }
    }
#pragma GCC unroll 6
    for (int i = 5; i >= 0; --i) {
      double s = b[i];
#pragma GCC unroll 6
      for (int j = i + 1; j < 6; ++j) s -= a[i][j] * b[j];
      b[i] = s * inv_pivot[i];
    }
  }

  // 1 / (|J|_1 |J^-1|_1), exact rather than estimated: U^-1 L^-1 is formed for all six
  // columns at once (row operations on a 6x6 block, which vectorise), cheaper here than the
  // iterative estimator's sequence of dependent triangular solves.
  double rcond() const noexcept {
    // |J^-1|_1 = |U^-1 L^-1 P|_1 = |U^-1 L^-1|_1: the permutation only reorders columns.
    double x[6][6];  // first L^-1 (unit lower triangular), then U^-1 L^-1
#pragma GCC unroll 6
    for (int j = 0; j < 6; ++j) {
#pragma GCC unroll 6
      for (int i = 0; i < 6; ++i) x[i][j] = (i == j) ? 1.0 : 0.0;
#pragma GCC unroll 6
      for (int i = j + 1; i < 6; ++i) {
        double s = -a[i][j];
#pragma GCC unroll 6
        for (int k = j + 1; k < i; ++k) s -= a[i][k] * x[k][j];
        x[i][j] = s;
      }
    }
#pragma GCC unroll 6
    for (int i = 5; i >= 0; --i) {
#pragma GCC unroll 6
      for (int k = i + 1; k < 6; ++k) {
        const double f = a[i][k];
#pragma GCC unroll 6
        for (int j = 0; j < 6; ++j) x[i][j] -= f * x[k][j];
      }
#pragma GCC unroll 6
      for (int j = 0; j < 6; ++j) x[i][j] *= inv_pivot[i];
    }
    const double inv_norm = norm1Of(x);
    if (!(inv_norm > 0.0) || !std::isfinite(inv_norm) || !(norm1 > 0.0)) return 0.0;
    return 1.0 / (norm1 * inv_norm);
  }
};

}  // namespace

// Newton in the base frame. With s_k = R P_k + p - B_k, l_k = |s_k| and n_k = s_k / l_k,
// a left perturbation T' = (Exp(phi) R, p + rho) changes l_k by n_k . (rho + phi x R P_k),
// so the row of the base-frame Jacobian is [n_k^T, ((R P_k) x n_k)^T]. It needs no R^T and
// spans the same step as the right-perturbation Jacobian of inverse.hpp (J_b = J_p Ad).
// Each iteration computes the residuals first and the Jacobian rows only if a step follows.
FkSummary forwardKinematics(const Geometry& g, const StrutLengths& lengths, const Pose& T_b_p_seed, Pose* T_b_p,
                            const FkOptions& options) noexcept {
  FkSummary summary;
  summary.out_of_stroke = 0;
#pragma GCC unroll 6
  for (int k = 0; k < 6; ++k) {
    if (!(lengths[k] >= g.strut_min && lengths[k] <= g.strut_max)) summary.out_of_stroke |= 1u << k;
  }
  Pose T = T_b_p_seed;
  *T_b_p = T;
  if (!lengths.allFinite() || !T.allFinite()) {
    summary.status = FkStatus::NonFinite;
    summary.residual = std::numeric_limits<double>::quiet_NaN();
    return summary;
  }
  const double* P = g.P_p.data();  // column k at 3k (column-major)
  const double* B = g.B_b.data();
  double a_b[6][3], s_b[6][3], inv_l[6], r[6], J[6][6];
  auto jacobianRows = [&] {
#pragma GCC unroll 6
    for (int k = 0; k < 6; ++k) {
      const double nx = s_b[k][0] * inv_l[k], ny = s_b[k][1] * inv_l[k], nz = s_b[k][2] * inv_l[k];
      J[k][0] = nx;
      J[k][1] = ny;
      J[k][2] = nz;
      J[k][3] = a_b[k][1] * nz - a_b[k][2] * ny;  // (R P_k) x n_k
      J[k][4] = a_b[k][2] * nx - a_b[k][0] * nz;
      J[k][5] = a_b[k][0] * ny - a_b[k][1] * nx;
    }
  };
  const double cap_p2 = options.max_step_position * options.max_step_position;
  const double cap_r2 = options.max_step_rotation * options.max_step_rotation;
  Lu6 lu;
  bool factorised = false;
  for (int iteration = 0;; ++iteration) {
    double residual = 0.0;
    const double* R = T.R.data();  // column-major
#pragma GCC unroll 6
    for (int k = 0; k < 6; ++k) {
      const double px = P[3 * k], py = P[3 * k + 1], pz = P[3 * k + 2];
      a_b[k][0] = R[0] * px + R[3] * py + R[6] * pz;
      a_b[k][1] = R[1] * px + R[4] * py + R[7] * pz;
      a_b[k][2] = R[2] * px + R[5] * py + R[8] * pz;
      s_b[k][0] = a_b[k][0] + T.p.x() - B[3 * k];
      s_b[k][1] = a_b[k][1] + T.p.y() - B[3 * k + 1];
      s_b[k][2] = a_b[k][2] + T.p.z() - B[3 * k + 2];
      const double l = std::sqrt(s_b[k][0] * s_b[k][0] + s_b[k][1] * s_b[k][1] + s_b[k][2] * s_b[k][2]);
      inv_l[k] = 1.0 / l;
      r[k] = lengths[k] - l;
      residual = std::max(residual, std::abs(r[k]));
    }
    summary.iterations = iteration;
    summary.residual = residual;
    if (!std::isfinite(residual)) {
      summary.status = FkStatus::NonFinite;
      break;
    }
    if (residual <= options.residual_tolerance) {
      summary.status = FkStatus::Converged;
      break;
    }
    if (iteration >= options.max_iterations) {
      summary.status = FkStatus::MaxIterations;
      break;
    }
    jacobianRows();
    lu.factorSolve(J, r);  // r becomes the step xi = (rho, phi)
    factorised = true;
    // Cheap singularity screen on the pivots; the full figure is taken once at the end.
    if (!(lu.min_pivot > options.singular_rcond * lu.max_pivot)) {
      summary.status = FkStatus::Singular;
      break;
    }
    Vec3 rho(r[0], r[1], r[2]);
    Vec3 phi(r[3], r[4], r[5]);
    const double step_p2 = rho.squaredNorm();
    const double step_r2 = phi.squaredNorm();
    if (step_p2 > cap_p2 || step_r2 > cap_r2) {
      const double shrink = std::min(step_p2 > cap_p2 ? options.max_step_position / std::sqrt(step_p2) : 1.0,
                                     step_r2 > cap_r2 ? options.max_step_rotation / std::sqrt(step_r2) : 1.0);
      rho *= shrink;
      phi *= shrink;
    }
    T.R = lie::expSO3<double>(phi) * T.R;  // left update: R <- Exp(phi) R
    T.p += rho;
  }
  if (!factorised) {
    // Stopped at the seed: the figure is that of the seed's Jacobian.
    jacobianRows();
    double unused[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    lu.factorSolve(J, unused);
  }
  summary.rcond = lu.rcond();
  if (summary.status == FkStatus::Converged && !(summary.rcond > options.singular_rcond)) {
    // Converged onto a singular configuration: the lengths fit, but the pose is not unique.
    summary.status = FkStatus::Singular;
  }
  *T_b_p = T;
  return summary;
}

}  // namespace hexapose
