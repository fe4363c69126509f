#pragma once
/// Commissioning on the simulator (issue 9): the record of one simulated run, the prior a
/// user would start from (the scenario's nominal machine and the sensor file), the options
/// the sensor file implies, and the as-built truth in MachineModel terms (to score a fit;
/// never given to the identification).
#include "hexapose/commission/identify.hpp"
#include "hexapose/sim/hexapod.hpp"

namespace hexapose::commission {

/// The record of a run (commanded lengths, encoders, measured IMU, one clock).
CommissioningRecord recordFromRun(const sim::HexapodRunResult& run, const Geometry& geometry);

/// The prior from what a user knows: sim::HexapodNominal (drawing, data sheet, controller
/// configuration) and the sensor file `sensor`: IMU errors start at 0 with the file's
/// magnitudes as 1-sigma (per quantity the largest axis: a data-sheet spec, never the
/// per-axis values the simulator draws from).
fusion::MachineModel priorFromNominal(const sim::HexapodNominal& nominal, const imu::ImuModel& sensor);

/// Noise sigmas per sample and the band-limit group delay of the sensor file at rate_hz,
/// the encoder sigma from its resolution; everything else default.
IdentifyOptions optionsFor(const imu::ImuModel& sensor, double rate_hz, double encoder_resolution);

/// The simulator's truth as a MachineModel: per-strut m/k_k, I/m, CoM, c_k/k_k, backlash,
/// the IMU's true mount (as_built and the sensor model's own mount rotation), lever arm,
/// time offset (as_built's clock lag alone, the band limit's delay excluded: the quantity
/// identifyMachine fits and the estimator reads, fusion/machine_model.hpp), and the sensor file's deterministic bias
/// (with eq. 2's switch-on drift at time_since_power_on), scale factor and cross-axis terms, in the fit's gauge
/// (toIdentifiedGauge). The random bias processes (Gauss-Markov, random walk) are not in it.
fusion::MachineModel trueMachineModel(const sim::HexapodScenario& scenario, double time_since_power_on);

/// The biases a run's measured IMU samples carried, averaged over the samples i = 0, d, 2d, ...
/// (d = IdentifyOptions::imu_decimation, the IMU samples the fit uses): accelerometer [m/s^2]
/// and gyro [rad/s] in the sensor's axes. From the simulated sensor's own bias states
/// (HexapodRunResult::imu_bias), never from the record. Precondition: imu_decimation >= 1.
struct RecordBias {
  Vec3 accel = Vec3::Zero();
  Vec3 gyro = Vec3::Zero();
};
RecordBias recordMeanBias(const sim::HexapodRunResult& run, int imu_decimation);

/// The truth of one record: trueMachineModel with the biases `bias` (recordMeanBias), the bias
/// during the record that a fit's constant bias estimates. The in-run instability (Gauss-Markov,
/// 3 deg/h with a 100 s correlation time on the MEMS file) moves the gyro's over a 60 s record
/// by about 1.3e-5 rad/s against the identification's 8e-6 sigma: the deterministic bias alone
/// is not what the fit sees (docs/commissioning.md, "The bias truth").
fusion::MachineModel trueMachineModel(const sim::HexapodScenario& scenario, const RecordBias& bias);

/// The reference an identified model is scored against: the simulator's `truth` (its values)
/// with the `identified` model's sigmas, sag feed-forward and every other setting, so that
/// `estimate --machine` with either differs only in the values. Source "truth". A diagnostic
/// of the simulation: never what an estimator of a real machine could be given.
fusion::MachineModel truthReference(const fusion::MachineModel& truth, const fusion::MachineModel& identified);

/// Simulates `scenario` with `seed` and sets up its commissioning (recordFromRun,
/// priorFromNominal, optionsFor, trueMachineModel with the record's recordMeanBias at the default IMU decimation; the
/// description names scenario and seed). With `exact_imu` (a
/// diagnostic that separates the sensor model from the machine model) the record holds the sensor's error-free input
/// (true mount and time offset, no sensor errors), the truth is that of an ideal sensor and the IMU sigmas are 1e-3
/// m/s^2 and 1e-5 rad/s with no band limit. False with `why` when the simulation fails.
bool simulateCommissioning(const sim::HexapodScenario& scenario, uint64_t seed, bool exact_imu, CommissioningSetup* out,
                           std::string* why);

}  // namespace hexapose::commission
