#pragma once
/// A random plant drawn about a nominal hexapod scenario: the as-built deviations and the
/// IMU's constant errors, each from a 1-sigma of `PlantPriors`. A Monte-Carlo consistency
/// check of an estimator draws every seed's plant from the very priors the estimator states
/// (experiments/consistency.hpp), so the truth and the filter agree in distribution: a
/// consistent filter then has mean NEES = dimension and mean NIS = 1.
///
/// Distributions (n a standard normal, one per parameter, drawn in the order of the fields):
///   strut compliance   m / k_k = (m / k)(1 + s n), clamped to >= 0.1 (m / k): stiffness_factor
///   inertia            I_j (1 + s n), clamped to >= 0.1 I_j
///   CoM, mount, lever arm, bias, S entries: nominal + s n
///   damping time       c_k / k_k = (c / k)(1 + s n), clamped to >= 0
///   backlash           b_k = b + s n, clamped to >= 0
///   backlash offset    s n (the encoder clamps it to its play +-b_k / 2)
///   time offset        mu + s n, clamped to [0, 1 / sample rate] (the plant realises lags only)
/// The mass stays the nominal (the flex depends on m / k alone; a mass error would also move
/// the controller's sag feed-forward, which is configured, not estimated). The IMU's
/// Gauss-Markov bias and random walk keep their per-seed draw by the sensor (sensor_model.hpp).
#include <cstdint>

#include "hexapose/sim/hexapod.hpp"

namespace hexapose::sim {

/// 1-sigma of each deviation of the drawn plant from the scenario's nominal one (all zero:
/// that part is nominal). Relative sigmas are fractions of the nominal value.
struct PlantPriors {
  Vec6 compliance = Vec6::Zero();          ///< relative, of each strut's m / k_k [-]
  Vec3 inertia = Vec3::Zero();             ///< relative, of each principal moment about the CoM [-]
  Vec3 p_p_cg = Vec3::Zero();              ///< of the CoM in p [m] (nominal: the origin)
  Vec6 damping_time = Vec6::Zero();        ///< relative, of each c_k / k_k [-]
  Vec6 backlash = Vec6::Zero();            ///< of each drive's play about the encoder's nominal [m]
  Vec6 backlash_offset = Vec6::Zero();     ///< of where the play stands at t = 0 [m]
  Vec3 imu_mount_rotation = Vec3::Zero();  ///< per axis [rad]
  Vec3 imu_lever_arm = Vec3::Zero();       ///< per axis [m]
  double imu_time_offset_mean = 0.0;       ///< [s]
  double imu_time_offset_sigma = 0.0;      ///< [s]
  /// The IMU's constant biases: when `draw_imu` is set they replace the sensor file's fixed
  /// values by mean + sigma n per axis [m/s^2], [rad/s]; likewise each entry of the scale /
  /// misalignment matrices S [-] (their sigma per entry).
  bool draw_imu = false;
  Vec3 accel_bias_mean = Vec3::Zero(), accel_bias = Vec3::Zero();
  Vec3 gyro_bias_mean = Vec3::Zero(), gyro_bias = Vec3::Zero();
  Mat3 accel_scale_misalignment_mean = Mat3::Zero(), accel_scale_misalignment = Mat3::Zero();
  Mat3 gyro_scale_misalignment_mean = Mat3::Zero(), gyro_scale_misalignment = Mat3::Zero();
  /// Every sigma finite and >= 0, the time offset's mean finite; else false and why.
  bool isValid(std::string* why) const;
};

/// The scenario with as_built (and, with priors.draw_imu, the IMU's constant errors) replaced
/// by one draw about the scenario's nominal machine. Deterministic for (scenario, priors,
/// seed). Precondition: priors.isValid(). The result's isValid() holds when the scenario's does
/// (every clamp above keeps it so; a CoM, mount or lever arm beyond the plant's 0.5 m / 0.1 rad
/// / 0.1 m limits would need a sigma hundreds of times the estimator's priors).
HexapodScenario drawPlant(const HexapodScenario& scenario, const PlantPriors& priors, uint64_t seed);

}  // namespace hexapose::sim
