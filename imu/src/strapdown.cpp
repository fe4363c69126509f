#include "hexapose/imu/strapdown.hpp"

#include <Eigen/Geometry>  // cross
#include <cmath>

#include "hexapose/lie/so3.hpp"

namespace hexapose::imu {

StrapdownStatus strapdownStep(const NavState& x0, const ImuSample& s0, const ImuSample& s1, const Vec3& g_b,
                              NavState* x1, const ImuBias& bias) noexcept {
  const double dt = s1.t - s0.t;
  if (!std::isfinite(dt) || !s0.f_i.allFinite() || !s0.w_i.allFinite() || !s1.f_i.allFinite() || !s1.w_i.allFinite() ||
      !x0.R_b_i.allFinite() || !x0.v_b_i.allFinite() || !x0.p_b_i.allFinite()) {
    return StrapdownStatus::NonFinite;
  }
  if (!(dt > 0.0) || std::abs(s0.t - x0.t) > 1e-9 * std::max(1.0, std::abs(x0.t))) return StrapdownStatus::BadTimeStep;
  const Vec3 w0 = s0.w_i - bias.b_g, w1 = s1.w_i - bias.b_g;
  const Vec3 f0 = s0.f_i - bias.b_a, f1 = s1.f_i - bias.b_a;
  NavState x;
  x.t = s1.t;
  x.R_b_i = x0.R_b_i * lie::expSO3<double>(0.5 * (w0 + w1) * dt + w0.cross(w1) * (dt * dt / 12.0));
  const Vec3 a0 = x0.R_b_i * f0 + g_b;
  const Vec3 a1 = x.R_b_i * f1 + g_b;
  x.v_b_i = x0.v_b_i + 0.5 * (a0 + a1) * dt;
  x.p_b_i = x0.p_b_i + x0.v_b_i * dt + (a0 / 3.0 + a1 / 6.0) * (dt * dt);
  if (!x.R_b_i.allFinite() || !x.v_b_i.allFinite() || !x.p_b_i.allFinite()) return StrapdownStatus::NonFinite;
  *x1 = x;
  return StrapdownStatus::Ok;
}

}  // namespace hexapose::imu
