#pragma once
// The chart the vector-space solvers (KINSOL, hybrj) iterate in: x = (p, phi) in R^6 with
//   T(x) = (R0 Exp(phi), p),
// R0 the seed attitude, p the absolute platform position [m], phi a rotation vector [rad]
// perturbing R0 on the right (the tangent convention of hexapose/lie/so3.hpp). With
// c_k = R(x) P_k, s_k = c_k + p - B_k, n_k = s_k / |s_k|, the residual is
//   f_k(x) = |s_k| - l_k,
// and since R0 Exp(phi + d) = R(x) Exp(J_r(phi) d) (J_r the right Jacobian of SO(3),
// lie::rightJacobianSO3), d c_k / d phi = -R(x) [P_k]x J_r(phi) and
//   df_k/dx = [ n_k^T , (P_k x R(x)^T n_k)^T J_r(phi) ],
// the exact derivative, so each solver runs its own method unhandicapped.
#include "hexapose/kinematics/geometry.hpp"

namespace hexapose::fk_peers::detail {

inline Pose chartPose(const Mat3& R0, const Vec6& x) { return {R0 * expSO3(x.tail<3>()), x.head<3>()}; }

/// f (and J if non-null) at x. Returns false when anything is non-finite.
bool evaluateChart(const Geometry& g, const StrutLengths& lengths, const Mat3& R0, const Vec6& x, Vec6* f, Mat66* J);

}  // namespace hexapose::fk_peers::detail
