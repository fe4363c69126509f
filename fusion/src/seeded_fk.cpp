#include "hexapose/fusion/seeded_fk.hpp"

namespace hexapose::fusion {

SeededFkResult seededForwardKinematics(const Geometry& geometry, const StrutLengths& lengths, const Pose& T_b_p_imu,
                                       const Pose& T_b_p_fallback, Pose* T_b_p, const FkOptions& options) noexcept {
  SeededFkResult result;
  result.summary = forwardKinematics(geometry, lengths, T_b_p_imu, T_b_p, options);
  if (result.summary.converged() || result.summary.status == FkStatus::NonFinite) return result;
  // A wrong IMU seed can fall into another assembly mode's basin or a singular region;
  // the previous solution is the controller's usual seed.
  Pose retry;
  const FkSummary second = forwardKinematics(geometry, lengths, T_b_p_fallback, &retry, options);
  if (second.converged()) {
    result.summary = second;
    result.used_fallback = true;
    *T_b_p = retry;
  }
  return result;
}

}  // namespace hexapose::fusion
