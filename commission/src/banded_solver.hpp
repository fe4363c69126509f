#pragma once
/// Levenberg-Marquardt over a ceres::Problem whose unknowns form a chain plus a dense border
/// (banded_normal.hpp): each iteration assembles g and H = J^T J in the band + border layout
/// and solves (H + mu D) dx = -g with the block-banded Cholesky and the border's Schur
/// complement, O(n bw^2 6^3 + n P^2) instead of a general sparse factorization.
///
/// As Ceres' LEVENBERG_MARQUARDT trust region (trust_region_minimizer.cc,
/// levenberg_marquardt_strategy.cc): mu = 1 / radius, D = diag(H) clamped in the Jacobi-scaled
/// space to [min_lm_diagonal, max_lm_diagonal]; gain ratio rho = actual / model decrease; a
/// step is taken when rho > min_relative_decrease, and then radius /= max(1/3, 1 - (2 rho -
/// 1)^3) (Nielsen); a rejected or invalid step divides the radius by a factor that doubles
/// each time. Steps go through each block's manifold (Plus) and are projected onto the
/// problem's bounds; a border coordinate at a bound that the gradient pushes outwards is held
/// for that step (projected Gauss-Newton), and the model decrease is that of the projected
/// step. Stops as Ceres does: |cost change| <= function_tolerance cost or step norm <=
/// parameter_tolerance (|x| + parameter_tolerance), the candidate then not taken; the projected
/// gradient's max norm <= gradient_tolerance; max_iterations. Ceres' Jacobi scaling (fixed at
/// the start) sets the damping; a step whose model decrease is not positive is invalid.
#include <ceres/problem.h>

#include <string>
#include <vector>

#include "banded_normal.hpp"
#include "hexapose/core/enum_table.hpp"

namespace hexapose::commission::detail {

struct BandedSolverOptions {
  int bandwidth = 4;  ///< a residual reaches chain blocks j..j+bandwidth at most
  int threads = 1;
  int max_iterations = 50;  ///< steps tried (accepted or not)
  double function_tolerance = 1e-6;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  double initial_trust_region_radius = 1e4;
  double max_trust_region_radius = 1e16;
  double min_trust_region_radius = 1e-32;
  double min_lm_diagonal = 1e-6;
  double max_lm_diagonal = 1e32;
  double min_relative_decrease = 1e-3;
  int max_consecutive_invalid_steps = 5;
  /// After the iterations, factor the undamped H of the last linearisation: RankDeficient when
  /// it is singular (a chain pivot or the scaled Schur complement's reciprocal condition below
  /// min_reciprocal_condition). One factorization; off where a covariance follows anyway.
  bool check_rank = true;
  double min_reciprocal_condition = 1e-14;
  bool progress = false;  ///< one line per iteration to stdout
  bool isValid(std::string* why) const;
};

enum class BandedSolverStatus {
  Converged,      ///< a tolerance was reached
  NoConvergence,  ///< max_iterations reached (the parameters are the last accepted iterate)
  RankDeficient,  ///< converged or not, but J^T J is singular there: the minimiser is not unique
  Failed,         ///< no usable result (the message says why); the parameters are the last accepted iterate
};
inline constexpr EnumName<BandedSolverStatus> kBandedSolverStatusNames[] = {
    {BandedSolverStatus::Converged, "converged"},
    {BandedSolverStatus::NoConvergence, "no_convergence"},
    {BandedSolverStatus::RankDeficient, "rank_deficient"},
    {BandedSolverStatus::Failed, "failed"},
};
HEXAPOSE_ENUM_TABLE(BandedSolverStatus, kBandedSolverStatusNames, Failed);

struct BandedSolverSummary {
  BandedSolverStatus status = BandedSolverStatus::Failed;
  std::string message;
  int iterations = 0;  ///< steps tried, as Ceres counts them (not the candidate that met a tolerance)
  int successful_steps = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  int jacobian_evaluations = 0, cost_evaluations = 0, factorizations = 0;
  double jacobian_seconds = 0.0;  ///< residuals, Jacobians and their H, g
  double cost_seconds = 0.0;      ///< cost-only evaluations of the candidates
  double linear_seconds = 0.0;    ///< damping, factorization and the step's solve
  double total_seconds = 0.0;
  bool usable() const { return status == BandedSolverStatus::Converged || status == BandedSolverStatus::NoConvergence; }
  std::string report() const;
};

/// Minimises 0.5 sum rho(|r|^2) of `problem` over its non-constant blocks, `chain` being the
/// chain blocks in order (size 6, no manifold), every other variable block the border. The
/// parameter blocks hold the result (the last accepted iterate; the start when nothing was).
/// With `information`, H = J^T J and g at the returned parameters (the last linearisation:
/// the candidate that meets a tolerance is not taken) when the status is usable or
/// RankDeficient, for a covariance that follows.
BandedSolverSummary solveBanded(ceres::Problem& problem, const std::vector<double*>& chain,
                                const BandedSolverOptions& options, NormalEquations* information = nullptr);

}  // namespace hexapose::commission::detail
