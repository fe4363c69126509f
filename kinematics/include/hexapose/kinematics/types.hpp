#pragma once
/// Small fixed-size value types shared by every hexapose module (SI units throughout).
/// Vec3 and Mat3 are declared once, in hexapose/lie/types.hpp.
#include <Eigen/Core>

#include "hexapose/lie/types.hpp"

namespace hexapose {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat66 = Eigen::Matrix<double, 6, 6>;
/// Six strut lengths l_1..l_6 [m].
using StrutLengths = Vec6;
/// Six strut unit vectors (columns), each from base joint B_k to platform joint P_k, in b.
using StrutDirections = Eigen::Matrix<double, 3, 6>;
/// Six joint positions (columns), k = 1..6 [m].
using Joints = Eigen::Matrix<double, 3, 6>;

}  // namespace hexapose
