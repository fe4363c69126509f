#pragma once
/// The marginal covariance of a few parameter blocks of a problem whose other unknowns form a
/// chain (the deviation spline's control points): each residual reaches at most `bandwidth`+1
/// consecutive chain blocks and any of the border blocks. With the Gauss-Newton information
/// H = J^T J ordered chain first,
///   H = [A B; B^T C],  A block-banded,  cov(border) = (C - B^T A^-1 B)^-1,
/// and with the block-banded Cholesky A = U^T U, V = U^-T B: C - B^T A^-1 B = C - V^T V.
/// U and V are formed row block by row block in chain order (O(n bandwidth^2 + n border^2),
/// never a dense or QR factor of the whole problem, which ceres::Covariance's SPARSE_QR
/// builds). H comes from banded_normal.hpp (each residual block's Jacobian with the loss
/// function's correction applied, in each block's tangent space), as the banded solver's.
#include <ceres/problem.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "banded_normal.hpp"

namespace hexapose::commission::detail {

struct BandedCovarianceOptions {
  int bandwidth = 4;                        ///< a residual reaches chain blocks j..j+bandwidth at most
  int threads = 1;                          ///< for the Jacobian evaluation
  double min_reciprocal_condition = 1e-14;  ///< of the (diagonally scaled) Schur complement
};

/// Residual rows whose errors are not white: row k of a sequence of residual blocks (each
/// of `rows` rows, in chain order) carries, besides a white error, one Gauss-Markov (AR(1))
/// error per row k along the sequence, in the units the fit assumes unit variance in:
///   e_{i,k} = scale_{i,k} (sqrt(white_share) w_{i,k} + q_{i,k}),
///   q_{i,k} = rho_{i,k} q_{i-1,k} + sqrt(1 - rho_{i,k}^2) sqrt(correlated_share) n_{i,k},
/// w, n white with unit variance, so Var q = correlated_share and Corr(q_i, q_j) = the product
/// of rho over i < l <= j. (The encoders' quantisation: rho = exp(-|travel| / resolution)
/// between successive samples, correlated_share = (resolution^2 / 12) / encoder_sigma^2.)
struct CorrelatedRows {
  std::vector<ceres::ResidualBlockId> blocks;
  int rows = 0;
  /// blocks.size() x rows, row-major: row k of the q-th block of row k's sequence with the
  /// (q - 1)-th's (q = 0 unused); the sequence is `blocks` in order, or order[k]
  std::vector<double> rho;
  std::vector<double> scale;            ///< blocks.size() x rows, row-major, per block; empty: all 1
  std::vector<std::vector<int>> order;  ///< empty, or per row a permutation of the blocks' indices
  double correlated_share = 0.0;
  double white_share = 1.0;
};

struct BandedCovariance {
  std::vector<Eigen::MatrixXd> ambient;  ///< per wanted block, size x size (through its manifold)
  Eigen::MatrixXd tangent;               ///< joint, over the wanted blocks' tangent spaces in order
  /// The same from the information alone, (J^T J)^-1, every residual white (= ambient and
  /// tangent without `correlated`).
  std::vector<Eigen::MatrixXd> white_ambient;
  Eigen::MatrixXd white_tangent;
};

/// The covariance of `wanted`, marginalised over `chain` (blocks of size 6 without a
/// manifold, in chain order) and every other non-constant parameter block of `problem`.
/// False with `why` when a block is missing, the information is not positive definite (an
/// unobservable direction), or a residual reaches further along the chain than the bandwidth.
/// `information`, when given, is H at the problem's current values in the layout of `chain`
/// and options.bandwidth (the banded solver's last one, solveBanded's `information`): used
/// (and consumed) instead of evaluating the problem again.
///
/// With `correlated`, ambient and tangent are the sandwich: the covariance of the estimate when
/// those rows' errors are correlated as CorrelatedRows says, every other residual white (as
/// the fit assumes). Derivation (whitened residuals r = J dx - e, H = J^T W J the loss-corrected
/// Gauss-Newton information, W the loss weights rho'): to first order the fit moves by
/// dx = H^-1 J^T W e, so Cov dx = H^-1 J^T W Sigma W J H^-1, which is H^-1 for Sigma = I (the
/// white sigmas). The border's rows of H^-1 are K = S^-1 [-X^T, I] with X = A^-1 B = U^-1 V
/// (one back substitution of V through the band factor; S = C - V^T V, banded_normal.hpp), so
/// residual row r moves the border by S^-1 M_r with
///   M_r = sqrt(rho'_r) (J_{r,border}^T - X^T J_{r,chain}^T)
/// (the corrected J carries the other sqrt(rho')), and with Sigma = I + E on the correlated rows
///   Cov_border = S^-1 + S^-1 Delta S^-1,   Delta = sum_{r,s} M_r E_rs M_s^T.
/// Per row k, with M'_i = scale_i M_i, E = diag(scale) (a I + c R) diag(scale) - I (a, c the
/// white and correlated shares, R_ij = prod rho), the double sum over correlated pairs
/// collapses to a recursion along the sequence:
///   s_i = rho_i s_{i-1} + M'_i  (= sum_{j <= i} R_ij M'_j),   t_i = s_i - M'_i = rho_i s_{i-1},
///   sum_ij M'_i R_ij M'_j^T = sum_i (M'_i s_i^T + s_i M'_i^T) - sum_i M'_i M'_i^T,
///   Delta = c sum_i (M'_i t_i^T + t_i M'_i^T) + (a + c) sum_i M'_i M'_i^T - sum_i M_i M_i^T,
/// O(blocks rows P (6 bandwidth + P)), the last two terms cancelling when scale = 1 and a + c = 1.
/// (Outside Huber's quadratic region W is not I and the white part stays H^-1, as without
/// `correlated`.) False with `why` also when a correlated block is not in the problem or has
/// another number of rows.
bool bandedCovariance(ceres::Problem& problem, const std::vector<double*>& chain, const std::vector<double*>& wanted,
                      const BandedCovarianceOptions& options, BandedCovariance* out, std::string* why,
                      NormalEquations* information = nullptr, const CorrelatedRows* correlated = nullptr);

}  // namespace hexapose::commission::detail
