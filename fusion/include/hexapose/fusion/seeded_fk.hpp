#pragma once
/// Forward kinematics of the measured strut lengths seeded by the IMU pose (paper section 5:
/// the IMU pose is a good initial guess for the iterative FK of a general hexapod), with the
/// previous solution as the fallback seed. Allocation-free, noexcept.
#include "hexapose/kinematics/forward.hpp"

namespace hexapose::fusion {

struct SeededFkResult {
  FkSummary summary;           ///< of the solve that is kept
  bool used_fallback = false;  ///< the IMU seed failed and the fallback seed was used
};

/// Solves FK from T_b_p_imu; if that does not converge, from T_b_p_fallback.
SeededFkResult seededForwardKinematics(const Geometry& geometry, const StrutLengths& lengths, const Pose& T_b_p_imu,
                                       const Pose& T_b_p_fallback, Pose* T_b_p, const FkOptions& options = {}) noexcept;

}  // namespace hexapose::fusion
