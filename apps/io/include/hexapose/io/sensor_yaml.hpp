#pragma once
/// Sensor YAML (config/sensors/*.yaml): a one-axis accelerometer or a six-axis IMU, every
/// error term of imu/sensor_model.hpp. Non-SI values carry their unit in the key
/// (`noise_density_ug_per_rtHz`, `bias_mg`, `arw_deg_per_rth`, ...); each quantity may be
/// given in any one of its units. Unknown keys, a quantity given twice, and negative
/// densities, instabilities, random walks, ranges or steps are errors naming file and key.
///
///   name: ...            kind: single-axis-accelerometer | six-axis-imu
///   description: ...     source: ...          (free text: where the numbers come from)
///   accelerometer: {...}  gyroscope: {...}     (gyroscope for six-axis-imu only)
/// Keys of a section (scalars apply to every axis; a list gives one value per axis):
///   bias, scale_factor, cross_axis, mount_misalignment, noise_density, bias_instability,
///   correlation_time_s, random_walk, switch_on_drift {c0, c1, time_constant_s},
///   band_limit_hz, range, quantisation, voltage {zero_output_v, sensitivity_v_per_g,
///   adc_bits, adc_range_v}
/// (see sensorKeyHelp() for every accepted unit suffix).
#include <string>

#include "hexapose/imu/sensor_model.hpp"
#include "hexapose/io/yaml.hpp"

namespace hexapose::io {

struct SensorConfig {
  std::string name;
  bool six_axis = false;
  imu::SensorModel accelerometer = imu::idealSensor(1);  ///< single-axis sensors
  imu::ImuModel imu;                                     ///< six-axis sensors
};

/// Loads a sensor file; throws InputError naming file, line and key.
SensorConfig loadSensor(const std::string& path);
SensorConfig parseSensor(const YamlView& root);
/// The six-axis IMU of a sensor file (the commands' --sensor); throws InputError naming the
/// file and key 'kind' when it holds a single-axis sensor.
imu::ImuModel loadSixAxisImu(const std::string& path);

/// One line per accepted key and unit suffix (for error messages and --help).
std::string sensorKeyHelp();

}  // namespace hexapose::io
