#pragma once
/// The corrector options `hexapose estimate` builds for a simulated hexapod scenario, for the
/// tests and benchmarks that run the estimator on one: the sensor file's noise, band-limit
/// delay and ranges, the nominal machine model (the drawing, never the as-built truth) and the
/// encoder's resolution / sqrt(12).
#include <cmath>

#include "hexapose/fusion/pipeline.hpp"
#include "hexapose/fusion/pose_corrector.hpp"
#include "hexapose/sim/hexapod.hpp"

namespace hexapose::test {

inline fusion::CorrectorOptions nominalOptions(const sim::HexapodScenario& scenario, bool keep_filter_prior = false) {
  fusion::CorrectorOptions o;
  o.ekf = fusion::ekfOptionsFromImuModel(scenario.imu, scenario.sample_rate_hz);
  o.imu_delay = fusion::imuGroupDelay(scenario.imu, scenario.sample_rate_hz);
  o.accel_range = scenario.imu.accelerometer.range;
  o.gyro_range = scenario.imu.gyroscope.range;
  const sim::HexapodNominal d = scenario.nominal();
  o.machine = fusion::nominalMachineModel(d.platform_mass, d.platform_inertia, d.strut_stiffness, d.strut_damping,
                                          d.encoder_backlash, d.T_p_i.p);
  o.machine.sag = {d.sag_mass, d.sag_stiffness};
  o.strut_length_sigma = d.encoder_resolution / std::sqrt(12.0);
  o.keep_filter_prior = keep_filter_prior;
  fusion::adaptToHoldingGyro(scenario.geometry, &o);
  return o;
}

}  // namespace hexapose::test
