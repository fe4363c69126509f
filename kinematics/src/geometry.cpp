#include "hexapose/kinematics/geometry.hpp"

#include <cmath>
#include <numbers>

#include "hexapose/kinematics/inverse.hpp"

namespace hexapose {
namespace {

bool fail(std::string* why, const std::string& message) {
  if (why != nullptr) *why = message;
  return false;
}

bool jointsDistinct(const Joints& joints, const char* side, std::string* why) {
  for (int a = 0; a < 6; ++a) {
    for (int b = a + 1; b < 6; ++b) {
      if ((joints.col(a) - joints.col(b)).norm() < 1e-6) {
        return fail(why, std::string(side) + " joints " + std::to_string(a + 1) + " and " + std::to_string(b + 1) +
                             " coincide (closer than 1 um)");
      }
    }
  }
  return true;
}

}  // namespace

bool isValid(const Geometry& g, std::string* why) {
  if (!g.B_b.allFinite()) return fail(why, "base_joints contain a non-finite value");
  if (!g.P_p.allFinite()) return fail(why, "platform_joints contain a non-finite value");
  if (!jointsDistinct(g.B_b, "base", why) || !jointsDistinct(g.P_p, "platform", why)) return false;
  if (!std::isfinite(g.strut_min) || !std::isfinite(g.strut_max) || !(g.strut_min > 0.0) ||
      !(g.strut_min < g.strut_max)) {
    return fail(why, "strut_length needs 0 < min < max, got min " + std::to_string(g.strut_min) + " m, max " +
                         std::to_string(g.strut_max) + " m");
  }
  if (!g.T_b_p_home.allFinite() || !g.T_p_i.allFinite() || !g.p_p_tcp.allFinite() || !g.R_level_b.allFinite()) {
    return fail(why, "home_pose, imu, tcp or base attitude contain a non-finite value");
  }
  const StrutLengths home = inverseKinematics(g, g.T_b_p_home);
  if (const unsigned bad = strokeViolations(g, home)) {
    for (int k = 0; k < 6; ++k) {
      if (bad & (1u << k)) {
        return fail(why, "home_pose puts strut " + std::to_string(k + 1) + " at " + std::to_string(home[k]) +
                             " m, outside the stroke [" + std::to_string(g.strut_min) + ", " +
                             std::to_string(g.strut_max) + "] m");
      }
    }
  }
  const double ratio = singularValueRatio(g, g.T_b_p_home);
  if (!(ratio > 1e-9)) {
    return fail(why, "geometry is singular at its home pose (Jacobian singular-value ratio " + std::to_string(ratio) +
                         "): the struts cannot hold the platform");
  }
  return true;
}

Geometry defaultMachineToolGeometry() {
  // Joints in pairs: base pairs centred on 0, 120, 240 deg (+-10 deg, radius 0.5 m), platform
  // pairs on 60, 180, 300 deg (+-20 deg, radius 0.3 m); strut k joins neighbouring joints.
  constexpr double deg = std::numbers::pi / 180.0;
  const double base_deg[6] = {-10.0, 10.0, 110.0, 130.0, 230.0, 250.0};
  const double platform_deg[6] = {-40.0, 40.0, 80.0, 160.0, 200.0, 280.0};
  Geometry g;
  g.name = "machine-tool-hexapod";
  for (int k = 0; k < 6; ++k) {
    g.B_b.col(k) = Vec3(0.5 * std::cos(base_deg[k] * deg), 0.5 * std::sin(base_deg[k] * deg), 0.0);
    g.P_p.col(k) = Vec3(0.3 * std::cos(platform_deg[k] * deg), 0.3 * std::sin(platform_deg[k] * deg), 0.0);
  }
  g.strut_min = 0.60;
  g.strut_max = 1.10;
  g.T_b_p_home = Pose{Mat3::Identity(), Vec3(0.0, 0.0, 0.80)};
  g.T_p_i = Pose{Mat3::Identity(), Vec3(0.0, 0.0, 0.02)};
  g.p_p_tcp = Vec3(0.0, 0.0, -0.15);
  g.site.latitude_rad = 52.94 * deg;
  g.site.height_m = 50.0;
  return g;
}

}  // namespace hexapose
