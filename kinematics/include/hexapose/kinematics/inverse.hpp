#pragma once
/// Closed-form inverse kinematics: platform pose to six strut lengths.
///   l_k = | p_b_p + R_b_p * P_k - B_k |   (conventions.md)
/// The Jacobian uses the right perturbation T_b_p * Exp(xi), xi = (rho, phi) (pose.hpp):
///   d l_k / d xi = [ u_k^T , (P_k x u_k)^T ],   u_k = R_b_p^T n_k,
/// with n_k the unit strut vector in b; rows are expressed in the platform frame p.
#include "hexapose/kinematics/geometry.hpp"

namespace hexapose {

/// Strut lengths [m] of pose T_b_p. Optional outputs: unit strut vectors (B_k -> P_k, in b)
/// and the 6x6 Jacobian d_lengths_d_pose (right perturbation). Allocation-free.
StrutLengths inverseKinematics(const Geometry& geometry, const Pose& T_b_p, StrutDirections* n_b = nullptr,
                               Mat66* d_lengths_d_pose = nullptr) noexcept;

/// Bit k-1 set when strut k is outside [strut_min, strut_max]; 0 when all are inside.
unsigned strokeViolations(const Geometry& geometry, const StrutLengths& lengths) noexcept;

/// The unit-free conditioning of the pose: sigma_min / sigma_max of d_lengths_d_pose at T_b_p
/// with its rotation columns divided by the largest platform-joint radius, so that [m] and
/// [m/rad] columns compare (0 at a singularity, 1 at best). The one definition behind
/// isValid(geometry), AssemblyMode::singular_value_ratio and the FK benchmark's near-singular
/// cases. Uses a 6x6 SVD: not for the control loop's timing budget.
double singularValueRatio(const Geometry& geometry, const Pose& T_b_p);

}  // namespace hexapose
