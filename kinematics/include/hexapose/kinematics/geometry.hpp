#pragma once
/// The hexapod model: an immutable description of one Gough-Stewart machine.
/// Frames (conventions.md): b base, p platform, i IMU, tcp tool centre point.
#include <optional>
#include <string>

#include "hexapose/kinematics/pose.hpp"

namespace hexapose {

/// Where the machine stands; the imu module turns it into gravity (WGS84 normal gravity).
struct Site {
  double latitude_rad = 0.0;
  double height_m = 0.0;
  /// A given gravity magnitude [m/s^2] that overrides normal gravity, if set.
  std::optional<double> gravity;
};

struct Geometry {
  std::string name;
  Joints B_b;                   ///< base joints B_k in b [m], column k-1
  Joints P_p;                   ///< platform joints P_k in p [m], column k-1
  double strut_min = 0.0;       ///< shortest strut [m]
  double strut_max = 0.0;       ///< longest strut [m]
  Pose T_b_p_home;              ///< home pose of the platform
  Pose T_p_i;                   ///< IMU mount in p
  Vec3 p_p_tcp = Vec3::Zero();  ///< TCP in p [m]
  /// Attitude of b relative to local level (R_level_b); identity for a level base.
  Mat3 R_level_b = Mat3::Identity();
  Site site;
};

/// Checks a geometry: finite values, no repeated joint on either side, 0 < min < max
/// stroke, the home pose inside the stroke and not singular. On failure returns false and,
/// if `why` is given, one sentence naming the problem.
bool isValid(const Geometry& geometry, std::string* why);

/// The default machine-tool hexapod (base joint radius 0.5 m, platform 0.3 m, joints in
/// pairs, home height 0.8 m); the same numbers as config/hexapods/machine-tool.yaml.
Geometry defaultMachineToolGeometry();

}  // namespace hexapose
