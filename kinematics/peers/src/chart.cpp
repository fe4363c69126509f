#include "chart.hpp"

#include <cmath>

namespace hexapose::fk_peers::detail {

bool evaluateChart(const Geometry& g, const StrutLengths& lengths, const Mat3& R0, const Vec6& x, Vec6* f, Mat66* J) {
  const Mat3 R = R0 * expSO3(x.tail<3>());
  const Mat3 Jr = J != nullptr ? lie::rightJacobianSO3<double>(x.tail<3>()) : Mat3::Identity();
  for (int k = 0; k < 6; ++k) {
    const Vec3 c = R * g.P_p.col(k);
    const Vec3 s = c + x.head<3>() - g.B_b.col(k);
    const double l = s.norm();
    (*f)[k] = l - lengths[k];
    if (J != nullptr) {
      const Vec3 n = s / l;
      J->block<1, 3>(k, 0) = n.transpose();
      J->block<1, 3>(k, 3) = g.P_p.col(k).cross(R.transpose() * n).transpose() * Jr;
    }
  }
  return f->allFinite() && (J == nullptr || J->allFinite());
}

}  // namespace hexapose::fk_peers::detail
