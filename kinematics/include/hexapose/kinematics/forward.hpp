#pragma once
/// Forward kinematics: six strut lengths to the platform pose, by Newton's method on
/// SE(3) with the analytic Jacobian. Each step solves
///   J_b(T) xi = l_measured - l(T),   R <- Exp(phi) R,  p <- p + rho,
/// with the base-frame (left) Jacobian J_b (forward.cpp derives it; it spans the same step
/// as the right-perturbation Jacobian of inverse.hpp), so the rotation is updated through
/// the exponential map, never by adding angles.
/// The solve allocates nothing and throws nothing: it is safe in a 1 kHz control loop.
#include <string>

#include "hexapose/core/enum_table.hpp"
#include "hexapose/kinematics/geometry.hpp"

namespace hexapose {

enum class FkStatus {
  Converged,      ///< max |l(T) - l_measured| <= residual_tolerance
  MaxIterations,  ///< not converged within max_iterations (e.g. lengths no pose reaches)
  Singular,       ///< the Jacobian lost rank on the way (rcond < singular_rcond)
  NonFinite,      ///< NaN or Inf in the lengths or the seed, or produced on the way
};

inline constexpr EnumName<FkStatus> kFkStatusNames[] = {
    {FkStatus::Converged, "converged"},
    {FkStatus::MaxIterations, "max_iterations"},
    {FkStatus::Singular, "singular"},
    {FkStatus::NonFinite, "non_finite"},
};
HEXAPOSE_ENUM_TABLE(FkStatus, kFkStatusNames, NonFinite);

struct FkOptions {
  double residual_tolerance = 1e-12;  ///< on max_k |l_k(T) - l_k| [m]
  int max_iterations = 20;
  double singular_rcond = 1e-10;   ///< reciprocal condition (1-norm) below which J is singular
  double max_step_position = 0.2;  ///< per-iteration cap on |rho| [m] (keeps cold starts sane)
  double max_step_rotation = 0.5;  ///< per-iteration cap on |phi| [rad]
  /// Checks the options; on failure returns false and says why.
  bool isValid(std::string* why) const;
};

struct FkSummary {
  FkStatus status = FkStatus::NonFinite;
  int iterations = 0;     ///< Newton steps taken
  double residual = 0.0;  ///< final max_k |l_k(T) - l_k| [m]
  /// Reciprocal condition number estimate (1-norm) of the last factorised Jacobian:
  /// near 0 means near a singularity, where small length errors give large pose errors.
  double rcond = 0.0;
  /// Bit k-1 set when the *input* length k is outside the geometry's stroke.
  unsigned out_of_stroke = 0;
  bool converged() const noexcept { return status == FkStatus::Converged; }
};

/// Solves FK from the seed T_b_p_seed (for example the previous cycle's pose or the IMU
/// pose). On return T_b_p holds the last iterate (the solution when converged; never
/// meaningful otherwise). Allocation-free, noexcept.
FkSummary forwardKinematics(const Geometry& geometry, const StrutLengths& lengths, const Pose& T_b_p_seed, Pose* T_b_p,
                            const FkOptions& options = {}) noexcept;

}  // namespace hexapose
