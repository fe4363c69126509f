#pragma once
/// The paper's single-strut test bed (paper-notes.md, "Test bed and sensor"): one strut
/// carriage moved 100 mm along its axis, a laser-interferometer-like reference (the truth),
/// the motor-side encoder, and one Kistler-like accelerometer on the carriage, sensitive
/// along the axis (x), with y horizontal and z up.
///
/// Plant (integrated with CVODE), along the axis:
///   motor side   x_m' = v_c + w_s (x_c - x_m)              (servo with velocity feed-forward)
///   carriage     m x'' = k (x_m - x) + c (x_m' - x') + m a_vib(t)
/// with k, c from the strut mode (mode_hz, damping_ratio: k = m (2 pi f)^2, c = 2 zeta m 2 pi f),
/// so the carriage rings at the mode (the paper's 40 Hz) after each change of acceleration;
/// the encoder reads x_m and so never sees it. a_vib is the drive's vibration (the paper's
/// spectrum peaks near 160 and 270 Hz): sum_k A_k (|v_c| / v_peak) sin(2 pi f_k t + phase_k),
/// with a random phase per run.
/// The accelerometer sees the specific force (x'', 0, +g) in its case frame (the bed is
/// level), through the sensor model of sensor_model.hpp (voltage output and A/D included).
#include <cstdint>
#include <string>
#include <vector>

#include "hexapose/imu/sensor_model.hpp"
#include "hexapose/sim/profile.hpp"
#include "hexapose/sim/simulation.hpp"

namespace hexapose::sim {

struct Vibration {
  double frequency_hz = 0.0;
  double amplitude = 0.0;  ///< acceleration amplitude at peak commanded speed [m/s^2]
};

struct StrutBedScenario {
  std::string name = "strut-100mm";
  double sample_rate_hz = 1000.0;  ///< data rate of every output [Hz]
  double rest_before = 0.5;        ///< at rest before the move [s]
  double rest_after = 1.0;         ///< at rest after the move [s]
  double distance = 0.100;         ///< move length [m]
  double start_position = 0.0;     ///< carriage position at the start [m]
  double stroke_min = -0.05;       ///< carriage travel [m]
  double stroke_max = 0.25;
  ProfileSpec profile;
  double carriage_mass = 4.0;  ///< [kg]
  double mode_hz = 40.0;       ///< strut axial mode [Hz]
  double damping_ratio = 0.03;
  double servo_bandwidth_hz = 30.0;  ///< w_s / (2 pi) [Hz]
  std::vector<Vibration> vibration;
  EncoderModel encoder;
  imu::SensorModel accelerometer = imu::idealSensor(1);
  double gravity = 9.81;  ///< site gravity magnitude [m/s^2] (gravity.hpp)
  /// Time since power-on of run 1's first sample [s] (the switch-on drift, eq. (2)), and
  /// the spacing of consecutive runs [s].
  double power_on_time = 7200.0;
  double run_interval = 60.0;
  /// The zero-input record (paper: 2 h at 1 sample/s, from power-on).
  double zero_input_duration = 7200.0;
  double zero_input_rate_hz = 1.0;
  IntegratorOptions integrator;

  double duration() const;  ///< rest + move + rest [s]
  /// Checks every parameter (sensor included, at sample_rate_hz), the move inside the
  /// stroke; on failure returns false and says why.
  bool isValid(std::string* why) const;
};

/// One run, sampled at sample_rate_hz from t = 0. Truth is the carriage (laser-like).
struct StrutRunResult {
  SimSummary summary;
  std::vector<double> t;             ///< [s]
  std::vector<double> a, v, x;       ///< truth carriage acceleration, velocity, position [m/s^2, m/s, m]
  std::vector<double> commanded;     ///< commanded position x_c [m]
  std::vector<double> encoder;       ///< encoder reading of the motor side [m]
  std::vector<double> accel;         ///< measured acceleration along the axis [m/s^2]
  std::vector<double> volts;         ///< converter voltage [V] (empty unless a voltage sensor)
  double time_since_power_on = 0.0;  ///< at t = 0 [s]
};

/// Runs the test bed once; `run` (0-based) sets the power-on time and, with `seed`, the
/// random streams (runSeed). Deterministic for (scenario, seed, run).
/// Precondition: scenario.isValid().
StrutRunResult runStrutTestBed(const StrutBedScenario& scenario, uint64_t seed, int run = 0);

/// A static record of one sensor from power-on: 1-s samples (the logger's mean per second,
/// so neither the band limit nor the converter's step applies, and the white noise is
/// N sqrt(rate)); `f_case` is the
/// exact specific force in the sensor frame [m/s^2 or rad/s].
struct ZeroInputRecord {
  std::vector<double> t;
  std::vector<imu::Vec3> value;  ///< measured, per axis [SI]
  std::vector<double> volts;     ///< axis 1 voltage [V] (voltage sensors only)
};
ZeroInputRecord simulateZeroInput(const imu::SensorModel& model, const imu::Vec3& f_case, double duration,
                                  double rate_hz, uint64_t seed);

}  // namespace hexapose::sim
