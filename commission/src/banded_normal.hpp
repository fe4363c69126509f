#pragma once
/// The Gauss-Newton normal equations of a ceres::Problem whose unknowns form a chain (the
/// deviation spline's control points: each residual reaches at most `bandwidth`+1 consecutive
/// chain blocks) plus a dense border (every other variable block), and their block-banded
/// Cholesky factor. Shared by the banded covariance and the banded Levenberg-Marquardt solver.
///
/// Ordered chain first, in tangent space,
///   H = J^T J = [A B; B^T C],  g = J^T r,
/// A block-banded (6x6 blocks, upper band stored), B 6n x P, C P x P. The factor is
///   A = U^T U (U block upper-banded), V = U^-T B, S = C - V^T V (the border's Schur complement),
/// formed row block by row block in chain order: O(n bw^2 6^3 + n bw 6^2 P + n 6 P^2), never
/// a general sparse factor.
///
/// The residuals and Jacobians come from each residual block's own CostFunction and
/// LossFunction, evaluated directly (thread-safe const calls, as Ceres makes them), with the
/// loss applied as Ceres' Corrector applies it (internal/ceres/corrector.cc: the corrected
/// residual and Jacobian give 0.5 rho(|r|^2) its exact gradient and the Triggs Gauss-Newton
/// Hessian) and each border block's Jacobian taken through its manifold's PlusJacobian. This
/// is what Problem::Evaluate computes (tests/commission compares them), without its CRS matrix
/// and per-scalar scatter: each residual block's Jacobian is added block pair by block pair,
/// on `threads` threads that own disjoint chain ranges.
#include <ceres/manifold.h>
#include <ceres/problem.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <string>
#include <thread>
#include <vector>

namespace hexapose::commission::detail {

using Mat66 = Eigen::Matrix<double, 6, 6>;
using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// The variable blocks of a problem split into the chain and the border, and every residual
/// block's view of them. Built once per problem structure (the parameter values may change).
struct BandedLayout {
  int bandwidth = 0;
  std::vector<double*> chain;                           ///< n blocks of size 6 without manifold, in chain order
  std::vector<double*> border;                          ///< every other non-constant block
  std::vector<int> border_offset;                       ///< tangent offset of each border block within the border
  std::vector<int> border_ambient;                      ///< ambient size of each border block
  std::vector<int> border_tangent;                      ///< tangent size of each border block
  std::vector<const ceres::Manifold*> border_manifold;  ///< null without one
  int P = 0;                                            ///< border tangent size
  struct Residual {
    const ceres::CostFunction* cost = nullptr;
    const ceres::LossFunction* loss = nullptr;
    std::vector<double*> parameters;
    /// per parameter: chain index j >= 0, border index b as -(b + 1), kConstant for a constant block
    std::vector<int> slot;
    int lo = -1;  ///< first chain block reached (-1: none)
  };
  static constexpr int kConstant = -1000000000;
  std::vector<Residual> residuals;
  std::vector<ceres::ResidualBlockId> ids;  ///< of residuals[i], in Problem::GetResidualBlocks order
  /// residual indices per thread (disjoint chain rows), then a last group run alone (those
  /// straddling two threads' rows and those reaching no chain block)
  std::vector<std::vector<int>> groups;
  int n() const { return static_cast<int>(chain.size()); }
  int tangentSize() const { return 6 * n() + P; }
};

/// False with `why` when a chain block is missing, constant, not of size 6 or has a manifold,
/// or a residual reaches further along the chain than `bandwidth`.
bool makeBandedLayout(const ceres::Problem& problem, const std::vector<double*>& chain, int bandwidth, int threads,
                      BandedLayout* layout, std::string* why);

/// H and g in the layout's tangent order (chain, then border), and the cost 0.5 sum rho(|r|^2).
struct NormalEquations {
  int n = 0, bandwidth = 0, P = 0;
  std::vector<Mat66> band;  ///< A_{j, j+d} at j (bandwidth + 1) + d, d = 0..bandwidth
  RowMajorMatrix B;         ///< 6n x P
  Eigen::MatrixXd C;        ///< P x P (both triangles)
  Eigen::VectorXd g;        ///< 6n + P
  double cost = 0.0;
  Mat66& a(int j, int d) { return band[static_cast<size_t>(j) * static_cast<size_t>(bandwidth + 1) + d]; }
  const Mat66& a(int j, int d) const { return band[static_cast<size_t>(j) * static_cast<size_t>(bandwidth + 1) + d]; }
  void resize(int n, int bandwidth, int P);
  void setZero();
  /// y = H x (x, y of size 6n + P).
  void multiply(const Eigen::VectorXd& x, Eigen::VectorXd* y) const;
  /// The diagonal of H.
  Eigen::VectorXd diagonal() const;
};

/// Evaluates every residual block at the problem's current parameter values: the cost and,
/// with `out` not null, g and H (else only `cost`). False with `why` when a cost function
/// fails or returns a non-finite value.
bool evaluateBanded(const BandedLayout& layout, int threads, NormalEquations* out, double* cost, std::string* why);

/// Runs body(part, begin, end) on `parts` contiguous pieces of [0, n), piece t = [n t / parts,
/// n (t + 1) / parts): piece 0 on the calling thread, each other on a thread of its own;
/// returns when all are done. The split of the Schur complement's columns, the covariance's
/// back substitution and its residual influences.
template <class Body>
void forEachPart(long n, int parts, const Body& body) {
  std::vector<std::thread> pool;
  for (int t = 1; t < parts; ++t) pool.emplace_back(body, t, n * t / parts, n * (t + 1) / parts);
  body(0, 0L, n / parts);
  for (std::thread& th : pool) th.join();
}

/// Buffers of one residual block's evaluation (evaluateResidual; reused block after block).
struct ResidualEvaluation {
  std::vector<double> r;  ///< the residual, loss-corrected (as in H) when the Jacobians were asked for
  /// per parameter its tangent Jacobian (rows x tangent size, row-major; border blocks through
  /// their manifold; loss-corrected as in H), null for a constant block
  std::vector<const double*> tangent_of;
  double sqrt_rho1 = 1.0;  ///< sqrt(rho'(|r|^2)): 1 without a loss or inside Huber's quadratic region
  std::vector<std::vector<double>> ambient, tangent;
  std::vector<double*> jacobians;
};

/// Evaluates one residual block as evaluateBanded does (the same code): its residual, cost
/// 0.5 rho(|r|^2) and, with `jacobians`, its corrected tangent Jacobians. `plus`: plusJacobians'.
/// False with `why` when the cost function fails or the residual is not finite.
bool evaluateResidual(const BandedLayout& layout, const BandedLayout::Residual& residual,
                      const std::vector<RowMajorMatrix>& plus, bool jacobians, ResidualEvaluation* out, double* cost,
                      std::string* why);

/// Each border block's PlusJacobian at its current value (ambient x tangent, row-major; empty
/// without a manifold). False with `why` when a manifold fails.
bool plusJacobians(const BandedLayout& layout, std::vector<RowMajorMatrix>* plus, std::string* why);

/// Ceres' model cost change along a tangent `step` at the current values, -(J dx).(r + J dx / 2)
/// summed over the residual blocks (the loss corrected as in H): exact where dx.H.dx of the
/// normal equations is lost to rounding. One Jacobian evaluation.
bool modelDecrease(const BandedLayout& layout, int threads, const Eigen::VectorXd& step, double* model,
                   std::string* why);

/// Factors H in place (band -> U, B -> V, C -> S = C - V^T V). False with `why` when a chain
/// pivot block is not positive definite, with `min_pivot_ratio` (if given) the smallest
/// squared pivot of the chain over its diagonal entry (a scaled measure of how nearly singular
/// the chain is).
/// The border's substitution and Schur complement run on `threads` threads (column ranges).
bool factorChain(NormalEquations* h, int threads, std::string* why, double* min_pivot_ratio = nullptr);

/// With h factored and the Cholesky factor of its Schur complement, x = H^-1 b.
void solveFactored(const NormalEquations& h, const Eigen::LLT<Eigen::MatrixXd>& schur, const Eigen::VectorXd& b,
                   Eigen::VectorXd* x);

/// The reciprocal condition of the Schur complement scaled to a unit diagonal (its eigenvalues'
/// smallest over largest, negative when it is indefinite); -1 with `entry` >= 0 when a diagonal
/// entry is not positive (`entry` stays -1 otherwise).
double scaledReciprocalCondition(const Eigen::MatrixXd& S, int* entry = nullptr);

}  // namespace hexapose::commission::detail
