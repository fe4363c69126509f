#include "hexapose/kinematics/forward.hpp"

#include <Eigen/LU>
#include <cmath>

namespace hexapose {

const char* toString(FkStatus status) {
  switch (status) {
    case FkStatus::Converged:
      return "converged";
    case FkStatus::MaxIterations:
      return "max_iterations";
    case FkStatus::Singular:
      return "singular";
    case FkStatus::NonFinite:
      return "non_finite";
  }
  return "unknown";
}

bool FkOptions::isValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(residual_tolerance > 0.0)) return fail("residual_tolerance must be > 0");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(singular_rcond >= 0.0 && singular_rcond < 1.0)) return fail("singular_rcond must be in [0, 1)");
  if (!(max_step_position > 0.0) || !(max_step_rotation > 0.0)) return fail("step caps must be > 0");
  return true;
}

// Newton in the base frame. With s_k = R P_k + p - B_k, l_k = |s_k| and n_k = s_k / l_k,
// a left perturbation T' = (Exp(phi) R, p + rho) changes l_k by n_k . (rho + phi x R P_k),
// so the row of the base-frame Jacobian is [n_k^T, ((R P_k) x n_k)^T]. It needs no R^T and
// spans the same step as the right-perturbation Jacobian of inverse.hpp (J_b = J_p Ad).
FkSummary forwardKinematics(const Geometry& g, const StrutLengths& lengths, const Pose& T_b_p_seed, Pose* T_b_p,
                            const FkOptions& options) noexcept {
  FkSummary summary;
  summary.out_of_stroke = 0;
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
  Eigen::PartialPivLU<Mat66> lu;
  bool factorised = false;
  Mat66 J;
  Vec6 r;
  for (int iteration = 0;; ++iteration) {
    double residual = 0.0;
    for (int k = 0; k < 6; ++k) {
      const Vec3 a_b = T.R * g.P_p.col(k);
      const Vec3 s_b = a_b + T.p - g.B_b.col(k);
      const double l = s_b.norm();
      r[k] = lengths[k] - l;
      residual = std::max(residual, std::abs(r[k]));
      const Vec3 n_b = s_b / l;
      J.block<1, 3>(k, 0) = n_b.transpose();
      J.block<1, 3>(k, 3) = a_b.cross(n_b).transpose();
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
    lu.compute(J);
    factorised = true;
    // Cheap singularity screen on the pivots; the full estimate is taken once at the end.
    const auto d = lu.matrixLU().diagonal().cwiseAbs();
    if (!(d.minCoeff() > options.singular_rcond * d.maxCoeff())) {
      summary.status = FkStatus::Singular;
      break;
    }
    Vec6 xi = lu.solve(r);
    const double step_p = xi.head<3>().norm();
    const double step_r = xi.tail<3>().norm();
    const double shrink = std::min({1.0, options.max_step_position / step_p, options.max_step_rotation / step_r});
    if (shrink < 1.0) xi *= shrink;
    T.R = expSO3(xi.tail<3>()) * T.R;
    T.p += xi.head<3>();
  }
  if (factorised) {
    summary.rcond = lu.rcond();
  } else {
    lu.compute(J);
    summary.rcond = lu.rcond();
  }
  if (summary.status == FkStatus::Converged && !(summary.rcond > options.singular_rcond)) {
    // Converged onto a singular configuration: the lengths fit, but the pose is not unique.
    summary.status = FkStatus::Singular;
  }
  *T_b_p = T;
  return summary;
}

}  // namespace hexapose
