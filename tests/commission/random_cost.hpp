#pragma once
// A random residual over several parameter blocks for the banded solver and covariance tests:
//   r = u + q u.^2 - y,  u = M x over the concatenated blocks,
// M and y drawn once (y scaled by y_scale); q = 0 makes it linear.
#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <random>
#include <vector>

namespace hexapose::testing {

class RandomCost : public ceres::CostFunction {
 public:
  RandomCost(const std::vector<int>& sizes, int rows, double q, double y_scale, std::mt19937& rng) : q_(q) {
    set_num_residuals(rows);
    int cols = 0;
    for (int s : sizes) {
      mutable_parameter_block_sizes()->push_back(s);
      cols += s;
    }
    std::normal_distribution<double> g(0.0, 1.0);
    M_.resize(rows, cols);
    y_.resize(rows);
    for (int r = 0; r < rows; ++r) {
      y_[r] = y_scale * g(rng);
      for (int c = 0; c < cols; ++c) M_(r, c) = g(rng);
    }
  }
  bool Evaluate(double const* const* x, double* out, double** jac) const override {
    using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const std::vector<int32_t>& sizes = parameter_block_sizes();
    Eigen::VectorXd u = Eigen::VectorXd::Zero(num_residuals());
    int col = 0;
    for (size_t b = 0; b < sizes.size(); ++b) {
      u += M_.middleCols(col, sizes[b]) * Eigen::Map<const Eigen::VectorXd>(x[b], sizes[b]);
      col += sizes[b];
    }
    Eigen::Map<Eigen::VectorXd>(out, num_residuals()) = u + q_ * u.cwiseAbs2() - y_;
    if (jac == nullptr) return true;
    col = 0;
    for (size_t b = 0; b < sizes.size(); ++b) {
      if (jac[b] != nullptr) {
        Eigen::Map<RowMajorMatrix>(jac[b], num_residuals(), sizes[b]) =
            (Eigen::VectorXd::Ones(num_residuals()) + 2.0 * q_ * u).asDiagonal() * M_.middleCols(col, sizes[b]);
      }
      col += sizes[b];
    }
    return true;
  }

 private:
  double q_;
  Eigen::MatrixXd M_;
  Eigen::VectorXd y_;
};

}  // namespace hexapose::testing
