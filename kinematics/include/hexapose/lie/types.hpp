#pragma once
/// Fixed-size Eigen types of the Lie-group core (hexapose::lie), templated on the scalar so
/// that Ceres' autodiff Jets run through the same code, and the double aliases every hexapose
/// module uses (hexapose::Vec3, hexapose::Mat3), declared here once. Eigen only.
#include <Eigen/Core>

namespace hexapose {

namespace lie {
template <typename S>
using Vector3 = Eigen::Matrix<S, 3, 1>;
template <typename S>
using Matrix3 = Eigen::Matrix<S, 3, 3>;
template <typename S>
using Vector6 = Eigen::Matrix<S, 6, 1>;
template <typename S>
using Matrix6 = Eigen::Matrix<S, 6, 6>;
}  // namespace lie

using Vec3 = lie::Vector3<double>;
using Mat3 = lie::Matrix3<double>;

}  // namespace hexapose
