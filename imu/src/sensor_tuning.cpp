#include "hexapose/imu/sensor_tuning.hpp"

#include <algorithm>
#include <cmath>

namespace hexapose::imu {

double equivalentBiasRandomWalk(const AxisErrors& axis) {
  const double gm2 = axis.bias_instability > 0.0 && axis.correlation_time > 0.0
                         ? 2.0 * axis.bias_instability * axis.bias_instability / axis.correlation_time
                         : 0.0;
  return std::sqrt(axis.random_walk * axis.random_walk + gm2);
}

double voltsToSi(const VoltageOutput& v, double volts) { return (volts - v.zero_output) / v.sensitivity; }

BiasModel biasModelToSi(const BiasModel& model_volts, const VoltageOutput& v) {
  BiasModel m = model_volts;
  m.c0 = voltsToSi(v, model_volts.c0);
  m.c1 = model_volts.c1 / v.sensitivity;
  return m;
}

void tuneReduceFromSensor(const SensorModel& sensor, double rate_hz, ReduceOptions* options) {
  const AxisErrors& e = sensor.axis[0];
  options->smoother.accel_noise_density = std::max(e.white_density, 1e-7);
  options->smoother.bias_random_walk = equivalentBiasRandomWalk(e);
  options->sensor_delay_s = bandLimitGroupDelay(sensor, rate_hz);
}

}  // namespace hexapose::imu
