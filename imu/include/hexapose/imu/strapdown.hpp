#pragma once
/// Six-axis strapdown integration of the IMU frame i in the base frame b (a non-rotating
/// frame for a machine tool: Earth rate, 7.3e-5 rad/s, is far below the gyro noise of the
/// sensors considered and is not modelled).
///
/// Between samples s0 (t0) and s1 (t1 = t0 + dt), bias-corrected rate and specific force
/// are taken to vary linearly in time. Then, to second order in dt,
///   R1 = R0 Exp( (w0 + w1) dt / 2 + (w0 x w1) dt^2 / 12 )     (coning term)
///   a_k = R_k f_k + g_b                                        (k = 0, 1)
///   v1 = v0 + (a0 + a1) dt / 2
///   p1 = p0 + v0 dt + (a0 / 3 + a1 / 6) dt^2                   (exact for linear a(t))
/// so constant acceleration and constant rate are integrated exactly.
#include "hexapose/core/enum_table.hpp"
#include "hexapose/imu/imu_types.hpp"

namespace hexapose::imu {

/// Pose and velocity of the IMU frame i in b at time t.
struct NavState {
  double t = 0.0;
  Mat3 R_b_i = Mat3::Identity();
  Vec3 v_b_i = Vec3::Zero();  ///< velocity of the origin of i, in b [m/s]
  Vec3 p_b_i = Vec3::Zero();  ///< origin of i in b [m]
};

/// Sensor biases subtracted before integration: f = f_measured - b_a, w = w_measured - b_g.
struct ImuBias {
  Vec3 b_a = Vec3::Zero();  ///< [m/s^2]
  Vec3 b_g = Vec3::Zero();  ///< [rad/s]
};

enum class StrapdownStatus {
  Ok,
  NonFinite,    ///< NaN or Inf in a sample, the state or the result
  BadTimeStep,  ///< s1.t <= s0.t, or s0.t differs from the state's time
};

inline constexpr EnumName<StrapdownStatus> kStrapdownStatusNames[] = {
    {StrapdownStatus::Ok, "ok"},
    {StrapdownStatus::NonFinite, "non_finite"},
    {StrapdownStatus::BadTimeStep, "bad_time_step"},
};
HEXAPOSE_ENUM_TABLE(StrapdownStatus, kStrapdownStatusNames, BadTimeStep);
using ::hexapose::toString;

/// Integrates `x0` (at s0.t) to s1.t. Writes *x1 only when the status is Ok. Allocation-free.
StrapdownStatus strapdownStep(const NavState& x0, const ImuSample& s0, const ImuSample& s1, const Vec3& g_b,
                              NavState* x1, const ImuBias& bias = {}) noexcept;

}  // namespace hexapose::imu
