#pragma once
// The chart the vector-space solvers (KINSOL, hybrj) iterate in: x = (p, phi) in R^6 with
//   T(x) = (Exp(phi) R0, p),
// R0 the seed attitude, p the absolute platform position [m], phi a rotation vector [rad].
// With c_k = R(x) P_k, s_k = c_k + p - B_k, n_k = s_k / |s_k|, the residual is
//   f_k(x) = |s_k| - l_k,
// and since d(Exp(phi) b)/dphi = -[Exp(phi) b]x J_l(phi) (J_l the left Jacobian of SO(3),
// lie::leftJacobianSO3),
//   df_k/dx = [ n_k^T , (c_k x n_k)^T J_l(phi) ],
// the exact derivative, so each solver runs its own method unhandicapped.
#include "hexapose/kinematics/geometry.hpp"

namespace hexapose::fk_peers::detail {

inline Pose chartPose(const Mat3& R0, const Vec6& x) { return {expSO3(x.tail<3>()) * R0, x.head<3>()}; }

/// f (and J if non-null) at x. Returns false when anything is non-finite.
bool evaluateChart(const Geometry& g, const StrutLengths& lengths, const Mat3& R0, const Vec6& x, Vec6* f, Mat66* J);

}  // namespace hexapose::fk_peers::detail
