#pragma once
/// One interface over every forward-kinematics solver fk-bench compares: six strut lengths
/// [m] and a seed pose T_b_p_seed to a pose T_b_p, a status and an iteration count.
///
/// Solvers (names as on the command line):
///   hexapose        hexapose::forwardKinematics (Newton on SE(3), exponential-map update)
///   ceres-analytic  Ceres 2.1 Levenberg-Marquardt, DENSE_QR, on xi in R^6 with
///                   T_b_p = T_b_p_seed * Exp(xi) (hexapose::lie), analytic SizedCostFunction
///   ceres-autodiff  the same residual with AutoDiffCostFunction (the Lie core on Jets)
///   kinsol          SUNDIALS KINSOL 6.4 dense Newton with line search (KIN_LINESEARCH)
///   eigen-hybrj     Eigen unsupported HybridNonLinearSolver (MINPACK hybrj, analytic Jacobian)
///   rpy-newton      the CNC hexapod module baseline: Newton with the base-frame Jacobian rows,
///                   the angular step added to roll/pitch/yaw
/// Each solver builds its problem, memory and workspace once, in its constructor; solve()
/// reuses them. Not thread-safe: one solver object per thread.
#include <memory>
#include <span>
#include <string_view>

#include "hexapose/core/enum_table.hpp"
#include "hexapose/kinematics/geometry.hpp"

namespace hexapose::fk_peers {

/// The outcome a solver *claims*. The benchmark checks every claim against the lengths.
enum class SolveStatus {
  Converged,      ///< the solver's own convergence test passed
  Stalled,        ///< stopped on a step/progress test: may or may not be a solution
  MaxIterations,  ///< iteration or evaluation budget exhausted
  Singular,       ///< the Jacobian lost rank
  NonFinite,      ///< NaN/Inf in the input or produced on the way
  Failed,         ///< any other failure the solver reports
};

inline constexpr EnumName<SolveStatus> kSolveStatusNames[] = {
    {SolveStatus::Converged, "converged"},          {SolveStatus::Stalled, "stalled"},
    {SolveStatus::MaxIterations, "max_iterations"}, {SolveStatus::Singular, "singular"},
    {SolveStatus::NonFinite, "non_finite"},         {SolveStatus::Failed, "failed"},
};
HEXAPOSE_ENUM_TABLE(SolveStatus, kSolveStatusNames, Failed);
using ::hexapose::toString;

struct SolveResult {
  Pose T_b_p;  ///< last iterate (the solution when Converged)
  SolveStatus status = SolveStatus::Failed;
  const char* detail = "";  ///< the solver's own termination code (static string)
  int iterations = 0;       ///< accepted steps (Newton/LM/dogleg iterations)
};

class FkSolver {
 public:
  virtual ~FkSolver() = default;
  /// Command-line name, e.g. "kinsol".
  virtual const char* name() const = 0;
  /// Solves l(T_b_p) = lengths [m] from T_b_p_seed. Never throws for numerical trouble:
  /// every outcome is a status.
  virtual SolveResult solve(const StrutLengths& lengths, const Pose& T_b_p_seed) = 0;
};

/// Names of all solvers, in the order fk-bench reports them ("hexapose" first).
std::span<const char* const> solverNames();

/// A solver for `geometry` (copied), or nullptr for an unknown name.
std::unique_ptr<FkSolver> makeSolver(std::string_view name, const Geometry& geometry);

}  // namespace hexapose::fk_peers
