#include "hexapose/kinematics/inverse.hpp"

#include <Eigen/SVD>

namespace hexapose {

StrutLengths inverseKinematics(const Geometry& g, const Pose& T_b_p, StrutDirections* n_b,
                               Mat66* d_lengths_d_pose) noexcept {
  StrutLengths lengths;
  for (int k = 0; k < 6; ++k) {
    const Vec3 s_b = T_b_p.R * g.P_p.col(k) + T_b_p.p - g.B_b.col(k);
    const double l = s_b.norm();
    lengths[k] = l;
    if (n_b == nullptr && d_lengths_d_pose == nullptr) continue;
    const Vec3 n = s_b / l;
    if (n_b != nullptr) n_b->col(k) = n;
    if (d_lengths_d_pose != nullptr) {
      const Vec3 u_p = T_b_p.R.transpose() * n;
      d_lengths_d_pose->block<1, 3>(k, 0) = u_p.transpose();
      d_lengths_d_pose->block<1, 3>(k, 3) = g.P_p.col(k).cross(u_p).transpose();
    }
  }
  return lengths;
}

unsigned strokeViolations(const Geometry& g, const StrutLengths& lengths) noexcept {
  unsigned bits = 0;
  for (int k = 0; k < 6; ++k) {
    if (!(lengths[k] >= g.strut_min && lengths[k] <= g.strut_max)) bits |= 1u << k;
  }
  return bits;
}

double singularValueRatio(const Geometry& g, const Pose& T_b_p) {
  Mat66 J;
  inverseKinematics(g, T_b_p, nullptr, &J);
  const double scale = g.P_p.colwise().norm().maxCoeff();
  if (scale > 0.0) J.rightCols<3>() /= scale;
  const Eigen::JacobiSVD<Mat66> svd(J);
  const auto& s = svd.singularValues();
  return s(0) > 0.0 ? s(5) / s(0) : 0.0;
}

}  // namespace hexapose
