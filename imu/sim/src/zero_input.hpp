#pragma once
// The zero-input (static) records of both plants: what a logger of 1-s means records.
#include <cmath>
#include <cstddef>

#include "hexapose/imu/sensor_model.hpp"

namespace hexapose::sim::detail {

/// The sensor as a logger of 1-s means of its fast stream sees it: the band limit is far above
/// the logging rate and the converter's step averages out (dithered by the noise), so neither
/// applies.
inline imu::SensorModel asLoggerMeans(imu::SensorModel m) {
  m.band_limit_hz = 0.0;
  m.quantisation = 0.0;
  m.voltage.adc_bits = 0;
  return m;
}

/// Samples of a record of `duration` [s] at rate_hz [Hz], both ends included.
inline std::size_t zeroInputSamples(double duration, double rate_hz) {
  return static_cast<std::size_t>(std::floor(duration * rate_hz + 1e-9)) + 1;
}

}  // namespace hexapose::sim::detail
