#pragma once
/// Sensor error models for simulated accelerometers and gyroscopes, after equation (1) of
/// paper-notes.md (one accelerometer axis: da_x = b_a + s_sf a_x + s_y a_y + s_z a_z + w)
/// extended to a triad, plus the slow bias processes, the switch-on drift of equation (2),
/// the frequency response and the converter. Units are SI (m/s^2 or rad/s: "u" below);
/// configuration files convert at the edge (io/sensor_yaml.hpp).
///
/// Signal chain of one sample (input: the exact 3-vector x in the sensor's nominal frame,
/// e.g. f_i or w_i; output: axes k = 0..axes-1):
///   1. mounting misalignment   x_s = Exp(mount_rotation)^T x
///   2. scale / cross-axis      y = (I + S) x_s             (S diagonal: scale-factor errors)
///   3. bias terms              y_k += b_k + c0_k + c1_k exp(-(t_on + t)/T_k)     eq. (2)
///                                     + Gauss-Markov b_gm + random walk b_rw
///   4. band limit              2nd-order Butterworth low-pass at band_limit_hz
///   5. white noise             y_k += N_k sqrt(f_s) n,  n ~ N(0, 1)
///   6. saturation              clamp to +-range
///   7. converter               digital: round to a multiple of `quantisation`;
///                              voltage: v = v0 + s y, clipped and rounded by an A/D of
///                              `bits` over [v_min, v_max], y = (v - v0) / s
/// Every term is off at its default (zero); with all off, the output equals the input
/// exactly. The random terms are drawn from one std::mt19937_64 seeded at construction, in a
/// fixed order, so a seed gives the same record every time on one platform.
#include <array>
#include <cstdint>
#include <random>
#include <string>

#include "hexapose/imu/imu_types.hpp"

namespace hexapose::imu {

/// Error terms of one sensing axis, in the axis's SI unit u (m/s^2 or rad/s).
struct AxisErrors {
  double bias = 0.0;              ///< constant residual bias b [u]
  double white_density = 0.0;     ///< white-noise density N [u/sqrt(Hz)] (Allan: N / sqrt(tau))
  double bias_instability = 0.0;  ///< standard deviation of the Gauss-Markov bias [u]
  double correlation_time = 0.0;  ///< correlation time of the Gauss-Markov bias [s]
  double random_walk = 0.0;       ///< bias random walk K [u/sqrt(s)] (Allan: K sqrt(tau/3))
  /// Switch-on drift, equation (2): c0 + c1 exp(-t_since_power_on / drift_time_constant) [u].
  double drift_c0 = 0.0;
  double drift_c1 = 0.0;
  double drift_time_constant = 0.0;  ///< T [s]; 0 turns the exponential term off
};

/// An analog output read through an A/D converter (the paper's Kistler 8304B2 and 16-bit DAQ).
struct VoltageOutput {
  bool enabled = false;
  double zero_output = 2.5;  ///< output at zero input v0 [V]
  double sensitivity = 0.0;  ///< s [V/u], e.g. 1 V/g = 1/9.80665 V/(m/s^2)
  int adc_bits = 0;          ///< 0: no quantisation of the voltage
  double adc_min = 0.0;      ///< converter input range [V]
  double adc_max = 5.0;
};

/// A group of 1 or 3 axes of one kind (an accelerometer triad, a gyro triad, or the single
/// axis x of a one-axis accelerometer whose transverse axes are y and z).
struct SensorModel {
  int axes = 3;
  std::array<AxisErrors, 3> axis{};
  /// S in y = (I + S) x_s: diagonal = scale-factor errors, off-diagonal = cross-axis
  /// sensitivity (row k: how axis k responds to the other two; eq. (1) s_y, s_z).
  Mat3 scale_misalignment = Mat3::Zero();
  /// Rotation vector [rad] of the sensing axes relative to the nominal frame (mounting
  /// misalignment; a tilt leaks gravity into the sensitive axis).
  Vec3 mount_rotation = Vec3::Zero();
  double band_limit_hz = 0.0;  ///< -3 dB frequency of the response [Hz]; 0 = ideal (off)
  double range = 0.0;          ///< saturation at +-range [u]; 0 = off
  double quantisation = 0.0;   ///< output step of a digital sensor [u]; 0 = off
  VoltageOutput voltage;       ///< analog output path; when enabled `quantisation` is unused

  /// Checks the parameters for sampling at rate_hz [Hz]: finite, densities and
  /// sigmas >= 0, a correlation time > 0 where an instability is set, rate_hz at least
  /// twice band_limit_hz, a usable converter. On failure returns false and says why.
  bool isValid(double rate_hz, std::string* why) const;
};

/// The all-off model of `axes` axes: output == input.
SensorModel idealSensor(int axes = 3);

/// Low-frequency group delay [s] of the model's band limit as Sensor samples it at rate_hz
/// (the bilinear 2nd-order Butterworth): sqrt(2) / (2 pi f_c) for f_c << rate, 0 at
/// f_c = rate / 2 and without a band limit. A filter can undo it with a lead.
double bandLimitGroupDelay(const SensorModel& model, double rate_hz);

/// A causal 3-tap FIR c0 + c1 z^-1 + c2 z^-2 that undoes the model's band limit as Sensor
/// samples it at rate_hz: its response matches 1 / H(e^jw) of the bilinear biquad through
/// second order in w (DC gain 1, the biquad's group delay as an advance, its curvature).
/// The exact inverse is unusable (the biquad's double zero at z = -1 becomes a double pole).
/// Without a band limit (or at f_c >= rate / 2): {1, 0, 0}.
/// 200 Hz at 1 kHz (config/sensors/mems-industrial.yaml): c = {2.933, -2.894, 0.960}; the
/// residual of H C at 40 Hz is 0.51 % in gain and +0.58 deg (|HC - 1| = 1.1 %), against
/// 5.8 % and -1.0 deg (6.1 %) for the first-order lead x + tau (x - x_prev) with tau the
/// group delay; white noise added after the filter is amplified by sum c_k^2 = 17.9
/// (the lead: 4.84), 2.9 % gain error at 60 Hz, 16 % at 100 Hz (the lead: 12 %, 29 %).
std::array<double, 3> bandLimitInverseFir(const SensorModel& model, double rate_hz);

/// A running sensor: the model plus its state (random generator, slow biases, filter).
/// sample() allocates nothing and throws nothing.
class Sensor {
 public:
  /// `rate_hz`: the fixed sample rate; `time_since_power_on` [s] at the first sample
  /// (for the switch-on drift). Precondition: model.isValid(rate_hz).
  Sensor(const SensorModel& model, double rate_hz, uint64_t seed, double time_since_power_on = 0.0);

  /// The output for the exact input `x` (nominal frame) at time t [s] since the start
  /// of the record. Samples must come once per 1/rate_hz; components >= axes are 0.
  Vec3 sample(double t, const Vec3& x);
  /// The converter voltage of axis k of the last sample [V] (voltage output only).
  double lastVolts(int k) const { return volts_[k]; }
  /// The bias the last sample carried, step 3 of the chain before the band limit [u]: b_k, the
  /// switch-on drift at its instant and the Gauss-Markov and random-walk states it added (the
  /// truth of what a fit's bias over a record estimates, commission::trueMachineModel).
  Vec3 lastBias() const { return Vec3(bias_[0], bias_[1], bias_[2]); }

  const SensorModel& model() const { return model_; }

 private:
  SensorModel model_;
  Mat3 M_;  // (I + S) Exp(mount)^T
  double dt_, rate_hz_, t_on_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::array<double, 3> gm_{}, rw_{}, volts_{}, bias_{};
  // Butterworth biquad per axis (direct form II transposed).
  double b0_ = 1, b1_ = 0, b2_ = 0, a1_ = 0, a2_ = 0;
  std::array<double, 3> z1_{}, z2_{};
  bool first_ = true;
};

/// A six-axis IMU: an accelerometer triad and a gyro triad, both in the IMU frame i.
struct ImuModel {
  SensorModel accelerometer = idealSensor(3);
  SensorModel gyroscope = idealSensor(3);
  bool isValid(double rate_hz, std::string* why) const;
};

class ImuSensor {
 public:
  ImuSensor(const ImuModel& model, double rate_hz, uint64_t seed, double time_since_power_on = 0.0);
  /// Measured sample for the exact one (exactImuSample); allocation-free.
  ImuSample sample(const ImuSample& exact);
  /// The bias terms the last sample carried (Sensor::lastBias): f_i the accelerometer's
  /// [m/s^2], w_i the gyro's [rad/s], t the sample's stamp.
  ImuSample lastBias() const { return {t_, accel_.lastBias(), gyro_.lastBias()}; }

 private:
  Sensor accel_, gyro_;
  double t_ = 0.0;
};

}  // namespace hexapose::imu
