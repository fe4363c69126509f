#include "chart.hpp"

#include <cmath>

namespace hexapose::fk_peers::detail {

Mat3 leftJacobianSO3(const Vec3& phi) {
  const double t2 = phi.squaredNorm();
  double a, b;
  if (t2 < 1e-8) {
    a = 0.5 - t2 / 24.0;
    b = 1.0 / 6.0 - t2 / 120.0;
  } else {
    const double t = std::sqrt(t2);
    a = (1.0 - std::cos(t)) / t2;
    b = (t - std::sin(t)) / (t2 * t);
  }
  const Mat3 K = hat(phi);
  return Mat3::Identity() + a * K + b * (K * K);
}

bool evaluateChart(const Geometry& g, const StrutLengths& lengths, const Mat3& R0, const Vec6& x, Vec6* f, Mat66* J) {
  const Mat3 R = expSO3(x.tail<3>()) * R0;
  Mat3 Jl;
  if (J != nullptr) Jl = leftJacobianSO3(x.tail<3>());
  for (int k = 0; k < 6; ++k) {
    const Vec3 c = R * g.P_p.col(k);
    const Vec3 s = c + x.head<3>() - g.B_b.col(k);
    const double l = s.norm();
    (*f)[k] = l - lengths[k];
    if (J != nullptr) {
      const Vec3 n = s / l;
      J->block<1, 3>(k, 0) = n.transpose();
      J->block<1, 3>(k, 3) = c.cross(n).transpose() * Jl;
    }
  }
  return f->allFinite() && (J == nullptr || J->allFinite());
}

}  // namespace hexapose::fk_peers::detail
