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

struct BandedCovariance {
  std::vector<Eigen::MatrixXd> ambient;  ///< per wanted block, size x size (through its manifold)
  Eigen::MatrixXd tangent;               ///< joint, over the wanted blocks' tangent spaces in order
};

/// The covariance of `wanted`, marginalised over `chain` (blocks of size 6 without a
/// manifold, in chain order) and every other non-constant parameter block of `problem`.
/// False with `why` when a block is missing, the information is not positive definite (an
/// unobservable direction), or a residual reaches further along the chain than the bandwidth.
/// `information`, when given, is H at the problem's current values in the layout of `chain`
/// and options.bandwidth (the banded solver's last one, solveBanded's `information`): used
/// (and consumed) instead of evaluating the problem again.
bool bandedCovariance(ceres::Problem& problem, const std::vector<double*>& chain, const std::vector<double*>& wanted,
                      const BandedCovarianceOptions& options, BandedCovariance* out, std::string* why,
                      NormalEquations* information = nullptr);

}  // namespace hexapose::commission::detail
