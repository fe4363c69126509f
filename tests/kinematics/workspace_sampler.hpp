#pragma once
/// Poses sampled uniformly in a box around the home pose: +-position per axis [m] and
/// +-angle per roll/pitch/yaw [rad], deterministic for a seed.
#include <random>

#include "hexapose/kinematics/geometry.hpp"

namespace hexapose::test {

inline Pose samplePose(const Geometry& g, std::mt19937_64& rng, double position, double angle) {
  std::uniform_real_distribution<double> dp(-position, position), da(-angle, angle);
  const Vec3 dpos(dp(rng), dp(rng), dp(rng));
  const Vec3 rpy(da(rng), da(rng), da(rng));
  return Pose{g.T_b_p_home.R * rotationFromRpy(rpy), g.T_b_p_home.p + dpos};
}

}  // namespace hexapose::test
