#include "hexapose/sim/plant_draw.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "hexapose/sim/simulation.hpp"

namespace hexapose::sim {
namespace {

template <typename M>
bool finiteNonNegative(const M& m) {
  return m.allFinite() && (m.array() >= 0.0).all();
}

}  // namespace

bool PlantPriors::isValid(std::string* why) const {
  const bool ok =
      finiteNonNegative(compliance) && finiteNonNegative(inertia) && finiteNonNegative(p_p_cg) &&
      finiteNonNegative(damping_time) && finiteNonNegative(backlash) && finiteNonNegative(backlash_offset) &&
      finiteNonNegative(imu_mount_rotation) && finiteNonNegative(imu_lever_arm) &&
      std::isfinite(imu_time_offset_mean) && std::isfinite(imu_time_offset_sigma) && imu_time_offset_sigma >= 0.0 &&
      finiteNonNegative(accel_bias) && finiteNonNegative(gyro_bias) && finiteNonNegative(accel_scale_misalignment) &&
      finiteNonNegative(gyro_scale_misalignment) && accel_bias_mean.allFinite() && gyro_bias_mean.allFinite() &&
      accel_scale_misalignment_mean.allFinite() && gyro_scale_misalignment_mean.allFinite();
  if (!ok && why != nullptr) *why = "PlantPriors: every sigma must be finite and >= 0, every mean finite";
  return ok;
}

HexapodScenario drawPlant(const HexapodScenario& scenario, const PlantPriors& priors, uint64_t seed) {
  std::string why;
  HEXAPOSE_ENSURE(priors.isValid(&why), why);
  // a stream of its own, unrelated to the run seeds the plant's noise uses (runSeed(seed, run))
  std::mt19937_64 rng(runSeed(seed ^ 0x5eed'd4a3'0f91'a27bULL, -1));
  std::normal_distribution<double> normal(0.0, 1.0);
  const auto n = [&] { return normal(rng); };
  HexapodScenario s = scenario;
  HexapodAsBuilt a;
  Vec6 compliance;
  for (int k = 0; k < 6; ++k) {
    compliance[k] = std::max(0.1, 1.0 + priors.compliance[k] * n());
    a.stiffness_factor[k] = 1.0 / compliance[k];
  }
  a.platform_inertia = scenario.platform_inertia;
  for (int j = 0; j < 3; ++j) a.platform_inertia[j] *= std::max(0.1, 1.0 + priors.inertia[j] * n());
  for (int j = 0; j < 3; ++j) a.p_p_cg[j] = priors.p_p_cg[j] * n();
  for (int k = 0; k < 6; ++k) {
    // c_k / k_k = (c / k)(1 + s n): c_k / c = (1 + s n) k_k / k
    a.damping_factor[k] = std::max(0.0, 1.0 + priors.damping_time[k] * n()) * a.stiffness_factor[k];
  }
  Vec6 backlash;
  for (int k = 0; k < 6; ++k) backlash[k] = std::max(0.0, scenario.encoder.backlash + priors.backlash[k] * n());
  a.backlash = backlash;
  for (int k = 0; k < 6; ++k) a.backlash_offset[k] = priors.backlash_offset[k] * n();
  for (int j = 0; j < 3; ++j) a.imu_mount_rotation[j] = priors.imu_mount_rotation[j] * n();
  for (int j = 0; j < 3; ++j) a.imu_lever_arm_error[j] = priors.imu_lever_arm[j] * n();
  a.imu_time_offset =
      std::clamp(priors.imu_time_offset_mean + priors.imu_time_offset_sigma * n(), 0.0, 1.0 / scenario.sample_rate_hz);
  s.as_built = a;
  if (priors.draw_imu) {
    imu::SensorModel& acc = s.imu.accelerometer;
    imu::SensorModel& gyr = s.imu.gyroscope;
    for (int j = 0; j < 3; ++j) acc.axis[j].bias = priors.accel_bias_mean[j] + priors.accel_bias[j] * n();
    for (int j = 0; j < 3; ++j) gyr.axis[j].bias = priors.gyro_bias_mean[j] + priors.gyro_bias[j] * n();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        acc.scale_misalignment(r, c) =
            priors.accel_scale_misalignment_mean(r, c) + priors.accel_scale_misalignment(r, c) * n();
      }
    }
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        gyr.scale_misalignment(r, c) =
            priors.gyro_scale_misalignment_mean(r, c) + priors.gyro_scale_misalignment(r, c) * n();
      }
    }
  }
  return s;
}

}  // namespace hexapose::sim
