#pragma once
/// Central-difference Jacobians for checking analytic ones (basalt test_utils style).
#include <Eigen/Core>
#include <functional>

namespace hexapose::test {

/// d f / d x at x by central differences with step h: column j = (f(x + h e_j) - f(x - h e_j)) / 2h.
template <int Rows, int Cols>
Eigen::Matrix<double, Rows, Cols> numericJacobian(
    const std::function<Eigen::Matrix<double, Rows, 1>(const Eigen::Matrix<double, Cols, 1>&)>& f,
    const Eigen::Matrix<double, Cols, 1>& x, double h = 1e-6) {
  Eigen::Matrix<double, Rows, Cols> J;
  for (int j = 0; j < Cols; ++j) {
    Eigen::Matrix<double, Cols, 1> dx = Eigen::Matrix<double, Cols, 1>::Zero();
    dx[j] = h;
    J.col(j) = (f(x + dx) - f(x - dx)) / (2.0 * h);
  }
  return J;
}

}  // namespace hexapose::test
