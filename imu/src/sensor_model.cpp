#include "hexapose/imu/sensor_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "hexapose/core/ensure.hpp"
#include "hexapose/lie/so3.hpp"

namespace hexapose::imu {
namespace {

struct Biquad {
  double b0, b1, b2, a1, a2;
};

// Bilinear transform of the 2nd-order Butterworth, pre-warped at the cut-off f_c < rate / 2.
Biquad butterworthBiquad(double f_c, double rate_hz) {
  const double K = std::tan(std::numbers::pi * f_c / rate_hz);
  const double q = std::numbers::sqrt2;
  const double norm = 1.0 / (1.0 + q * K + K * K);
  const double b0 = K * K * norm;
  return {b0, 2.0 * b0, b0, 2.0 * (K * K - 1.0) * norm, (1.0 - q * K + K * K) * norm};
}

bool fail(std::string* why, const std::string& message) {
  if (why != nullptr) *why = message;
  return false;
}

bool finiteNonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

bool SensorModel::isValid(double rate_hz, std::string* why) const {
  if (axes != 1 && axes != 3) return fail(why, "a sensor has 1 or 3 axes, got " + std::to_string(axes));
  if (!std::isfinite(rate_hz) || !(rate_hz > 0.0)) return fail(why, "sample rate must be positive");
  for (int k = 0; k < axes; ++k) {
    const AxisErrors& e = axis[k];
    const std::string name = "axis " + std::to_string(k + 1) + ": ";
    if (!std::isfinite(e.bias) || !std::isfinite(e.drift_c0) || !std::isfinite(e.drift_c1)) {
      return fail(why, name + "bias and drift terms must be finite");
    }
    if (!finiteNonNegative(e.white_density)) return fail(why, name + "white-noise density must be >= 0");
    if (!finiteNonNegative(e.bias_instability)) return fail(why, name + "bias instability must be >= 0");
    if (!finiteNonNegative(e.random_walk)) return fail(why, name + "random walk must be >= 0");
    if (!finiteNonNegative(e.drift_time_constant)) return fail(why, name + "drift time constant must be >= 0");
    if (e.bias_instability > 0.0 && !(e.correlation_time > 0.0 && std::isfinite(e.correlation_time))) {
      return fail(why, name + "a bias instability needs a correlation time > 0");
    }
  }
  if (!scale_misalignment.allFinite() || !mount_rotation.allFinite()) {
    return fail(why, "scale/misalignment and mounting rotation must be finite");
  }
  if (!finiteNonNegative(band_limit_hz)) return fail(why, "band limit must be >= 0");
  if (band_limit_hz > 0.0 && rate_hz < 2.0 * band_limit_hz) {
    return fail(why, "sample rate " + std::to_string(rate_hz) + " Hz is below twice the band limit " +
                         std::to_string(band_limit_hz) + " Hz");
  }
  if (!finiteNonNegative(range)) return fail(why, "range must be >= 0");
  if (!finiteNonNegative(quantisation)) return fail(why, "quantisation step must be >= 0");
  if (voltage.enabled) {
    if (!std::isfinite(voltage.sensitivity) || voltage.sensitivity == 0.0) {
      return fail(why, "voltage output needs a finite non-zero sensitivity");
    }
    if (!std::isfinite(voltage.zero_output)) return fail(why, "zero-input voltage must be finite");
    if (voltage.adc_bits < 0 || voltage.adc_bits > 32) return fail(why, "A/D bits must be in 0..32");
    if (voltage.adc_bits > 0 && !(voltage.adc_max > voltage.adc_min)) {
      return fail(why, "A/D range needs max > min");
    }
  }
  return true;
}

SensorModel idealSensor(int axes) {
  SensorModel m;
  m.axes = axes;
  return m;
}

Sensor::Sensor(const SensorModel& model, double rate_hz, uint64_t seed, double time_since_power_on)
    : model_(model), dt_(1.0 / rate_hz), rate_hz_(rate_hz), t_on_(time_since_power_on), rng_(seed) {
  std::string why;
  HEXAPOSE_ENSURE(model.isValid(rate_hz, &why), "sensor model: " + why);
  const Mat3 R_mount = lie::expSO3<double>(model.mount_rotation);
  M_ = (Mat3::Identity() + model.scale_misalignment) * R_mount.transpose();
  for (int k = 0; k < model_.axes; ++k) {
    // Start the Gauss-Markov bias in its stationary distribution; the random walk at 0.
    if (model_.axis[k].bias_instability > 0.0) gm_[k] = model_.axis[k].bias_instability * normal_(rng_);
  }
  if (model_.band_limit_hz > 0.0) {
    const Biquad f = butterworthBiquad(model_.band_limit_hz, rate_hz);
    b0_ = f.b0;
    b1_ = f.b1;
    b2_ = f.b2;
    a1_ = f.a1;
    a2_ = f.a2;
  }
}

Vec3 Sensor::sample(double t, const Vec3& x) {
  const Vec3 y_lin = M_ * x;
  Vec3 out = Vec3::Zero();
  const double t_on = t_on_ + t;
  for (int k = 0; k < model_.axes; ++k) {
    const AxisErrors& e = model_.axis[k];
    double y = y_lin[k] + e.bias + e.drift_c0;
    double b = e.bias + e.drift_c0;  // the same terms on their own (lastBias)
    if (e.drift_c1 != 0.0 && e.drift_time_constant > 0.0) {
      const double drift = e.drift_c1 * std::exp(-t_on / e.drift_time_constant);
      y += drift;
      b += drift;
    }
    if (e.bias_instability > 0.0) {
      y += gm_[k];
      b += gm_[k];
      const double phi = std::exp(-dt_ / e.correlation_time);
      gm_[k] = phi * gm_[k] + e.bias_instability * std::sqrt(1.0 - phi * phi) * normal_(rng_);
    }
    if (e.random_walk > 0.0) {
      y += rw_[k];
      b += rw_[k];
      rw_[k] += e.random_walk * std::sqrt(dt_) * normal_(rng_);
    }
    bias_[k] = b;
    if (model_.band_limit_hz > 0.0) {
      if (first_) {  // start in steady state for the first input (no switch-on transient)
        z1_[k] = y * (1.0 - b0_);
        z2_[k] = y * (b2_ - a2_);
      }
      const double f = b0_ * y + z1_[k];
      z1_[k] = b1_ * y - a1_ * f + z2_[k];
      z2_[k] = b2_ * y - a2_ * f;
      y = f;
    }
    if (e.white_density > 0.0) y += e.white_density * std::sqrt(rate_hz_) * normal_(rng_);
    if (model_.range > 0.0) y = std::clamp(y, -model_.range, model_.range);
    if (model_.voltage.enabled) {
      const VoltageOutput& v = model_.voltage;
      double volts = v.zero_output + v.sensitivity * y;
      if (v.adc_bits > 0) {
        const double lsb = (v.adc_max - v.adc_min) / std::ldexp(1.0, v.adc_bits);
        const double max_code = std::ldexp(1.0, v.adc_bits) - 1.0;
        const double code = std::clamp(std::floor((volts - v.adc_min) / lsb + 0.5), 0.0, max_code);
        volts = v.adc_min + code * lsb;
      }
      volts_[k] = volts;
      y = (volts - v.zero_output) / v.sensitivity;
    } else if (model_.quantisation > 0.0) {
      y = model_.quantisation * std::round(y / model_.quantisation);
    }
    out[k] = y;
  }
  first_ = false;
  return out;
}

bool ImuModel::isValid(double rate_hz, std::string* why) const {
  std::string reason;
  if (accelerometer.axes != 3 || gyroscope.axes != 3) return fail(why, "a six-axis IMU has 3 + 3 axes");
  if (!accelerometer.isValid(rate_hz, &reason)) return fail(why, "accelerometer: " + reason);
  if (!gyroscope.isValid(rate_hz, &reason)) return fail(why, "gyroscope: " + reason);
  return true;
}

ImuSensor::ImuSensor(const ImuModel& model, double rate_hz, uint64_t seed, double time_since_power_on)
    : accel_(model.accelerometer, rate_hz, seed, time_since_power_on),
      gyro_(model.gyroscope, rate_hz, seed ^ 0x9e3779b97f4a7c15ULL, time_since_power_on) {}

ImuSample ImuSensor::sample(const ImuSample& exact) {
  ImuSample s;
  s.t = exact.t;
  t_ = exact.t;
  s.f_i = accel_.sample(exact.t, exact.f_i);
  s.w_i = gyro_.sample(exact.t, exact.w_i);
  return s;
}

double bandLimitGroupDelay(const SensorModel& model, double rate_hz) {
  if (!(model.band_limit_hz > 0.0) || !(rate_hz > 0.0)) return 0.0;
  // At f_c = rate / 2 the pre-warp is infinite; the limit is a delay of 0.
  const Biquad f = butterworthBiquad(std::min(model.band_limit_hz, rate_hz * (0.5 - 1e-9)), rate_hz);
  // DC group delay of (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2), in samples.
  const double samples = (f.b1 + 2.0 * f.b2) / (f.b0 + f.b1 + f.b2) - (f.a1 + 2.0 * f.a2) / (1.0 + f.a1 + f.a2);
  return std::max(0.0, samples) / rate_hz;
}

std::array<double, 3> bandLimitInverseFir(const SensorModel& model, double rate_hz) {
  if (!(model.band_limit_hz > 0.0) || !(rate_hz > 0.0) || !(model.band_limit_hz < 0.5 * rate_hz))
    return {1.0, 0.0, 0.0};
  const Biquad f = butterworthBiquad(model.band_limit_hz, rate_hz);
  // Moments m_j = sum_n n^j x_n of B = {b0, b1, b2} and A = {1, a1, a2}: x(e^jw) = m0 - j w m1
  // - w^2 / 2 m2 + O(w^3). G = 1 / H = A / B as a formal series in w: A = G * B gives
  // A0 = G0 B0, A1 = G1 B0 + G0 B1, A2 = G2 B0 + 2 G1 B1 + G0 B2.
  const double B0 = f.b0 + f.b1 + f.b2, B1 = f.b1 + 2.0 * f.b2, B2 = f.b1 + 4.0 * f.b2;
  const double A0 = 1.0 + f.a1 + f.a2, A1 = f.a1 + 2.0 * f.a2, A2 = f.a1 + 4.0 * f.a2;
  const double G0 = A0 / B0;
  const double G1 = (A1 - G0 * B1) / B0;
  const double G2 = (A2 - 2.0 * G1 * B1 - G0 * B2) / B0;
  // The FIR with these three moments: c0 + c1 + c2 = G0, c1 + 2 c2 = G1, c1 + 4 c2 = G2.
  const double c2 = 0.5 * (G2 - G1);
  const double c1 = G1 - 2.0 * c2;
  return {G0 - c1 - c2, c1, c2};
}

}  // namespace hexapose::imu
