#pragma once
/// Single-axis accelerometer and 1-D motion files of conventions.md:
///   accelerometer `t, a` (s, m/s^2) or `t, volts` (s, V; the sensor file converts),
///   1-D motion `t, a, v, x` (s, m/s^2, m/s, m), encoder displacement `t, x` (s, m).
#include <optional>
#include <string>
#include <vector>

#include "hexapose/imu/sensor_model.hpp"

namespace hexapose::io {

struct AccelRecord {
  std::vector<double> t;      ///< [s], strictly increasing (checked)
  std::vector<double> a;      ///< [m/s^2] (converted from volts when the file has no `a`)
  std::vector<double> volts;  ///< raw volts when the file has a `volts` column
  std::vector<long> lines;
  bool from_volts = false;  ///< true when `a` was converted from `volts`
};

/// Reads `t, a` (preferred when present) or `t, volts` converted with the sensor's voltage
/// output a = (V - zero_output) / sensitivity (needs `sensor` with voltage enabled). Checks
/// strict time order and at least `min_samples` rows; throws InputError naming file and line.
AccelRecord readAccelCsv(const std::string& path, const imu::SensorModel* sensor, size_t min_samples = 3);

/// Reads `t, x` (s, m) with strict time order (an encoder or a 1-D position record).
void readPositionCsv(const std::string& path, std::vector<double>* t, std::vector<double>* x);

/// Writes `t, a, v, x`.
void writeMotionCsv(const std::string& path, const std::vector<double>& t, const std::vector<double>& a,
                    const std::vector<double>& v, const std::vector<double>& x,
                    const std::vector<std::string>& comments = {});

}  // namespace hexapose::io
