#pragma once
/// Parametric-bootstrap bias correction of a simulated commissioning (issue 9,
/// docs/commissioning.md "Parametric-bootstrap bias correction").
///
/// The fit's estimate theta_hat is biased by the deviation spline's incidental parameters (the
/// same sign on every seed). The bootstrap estimates that bias from the identified machine
/// itself: it builds a plant whose truth is theta_hat (bootstrapScenario: the identified file
/// plus the nominal drawing and the sensor file for what the file does not hold, never the
/// scenario's as-built truth), simulates the same commanded excitation with N new seeds,
/// identifies each replica r with the same prior and options, and takes
///   b_hat = mean_r (theta*_r - theta_r),     theta_bc = theta_hat - b_hat,
/// with theta_r the replica plant's truth (= theta_hat, but for the IMU biases: the record mean
/// of the replica's in-run bias states, commission::trueMachineModel(plant, recordMeanBias)).
/// The corrected sigma adds the bias estimate's own Monte-Carlo variance:
///   sigma_bc = sqrt(sigma_fit^2 + s_r^2 / N),  s_r the replicas' sample spread of theta*_r - theta_r.
/// The bootstrap estimates the bias at theta_hat, not at the truth: a first-order correction
/// whose error is the bias's slope times theta_hat - theta. With K iterations the bias is
/// estimated again at the last corrected model (the same N seeds: common random numbers),
///   theta_{j+1} = theta_hat - b_hat(theta_j),  theta_0 = theta_hat,
/// a fixed-point iteration towards theta_hat = theta + b(theta) (it converges where the bias's
/// slope is below 1); s_r is the last iteration's. Costs K N simulations and K N fits.
#include <cstdint>
#include <string>
#include <vector>

#include "hexapose/commission/identify.hpp"
#include "hexapose/sim/hexapod.hpp"

namespace hexapose::commission {

struct BootstrapOptions {
  int replicas = 3;    ///< N >= 2 (the spread s_r needs two)
  int iterations = 1;  ///< K >= 1: how often the bias is estimated, at theta_hat first, then at the last correction
  uint64_t seed = 0;   ///< the identified run's seed; replica r simulates with bootstrapSeed(seed, r)
  /// Which parameters to correct, by the group of their JSON names (the name before `[k]`:
  /// `mass_over_stiffness`, `center_of_mass`, `accel_scale_factor`, `time_offset`, ...;
  /// bootstrapGroups()); empty: every group. Only observable parameters are ever corrected.
  std::vector<std::string> groups;
  bool isValid(std::string* why) const;
};

/// The parameter groups of flattenModel's names (the name before `[k]`), in its order.
std::vector<std::string> bootstrapGroups();

/// The seed of replica r (0-based) of a run with seed `seed`: a splitmix64 step of seed and r,
/// never the run's own seed.
uint64_t bootstrapSeed(uint64_t seed, int replica);

/// The plant whose truth is `model`: `scenario`'s nominal part (geometry, moves, rates, the
/// nominal mass, inertia, mode, servo, sag feed-forward, encoder, integrator) with as_built
/// rebuilt from `model` alone (the scenario's as_built is dropped): the nominal platform mass,
/// stiffness k_k = m / (m/k)_k, damping c_k = damping_time_k k_k, inertia (I/m) m, the CoM, the
/// backlash (play centred at t = 0), the IMU's mount rotation, lever-arm error and time offset
/// (clamped to the simulator's [0, 1 / rate]). The sensor keeps the file's noise, in-run bias
/// processes, band limit, range and quantisation; its deterministic errors are the model's
/// (constant bias = the model's, no switch-on drift, S = the model's S_a and S_g, the sensors'
/// own mount rotations 0: the model's gauge holds them in imu_mount_rotation).
/// trueMachineModel(bootstrapScenario(s, m), 0.0) == m in every value (to rounding) when the
/// time offset is within the simulator's range and m's S_a is symmetric (the fit's gauge).
sim::HexapodScenario bootstrapScenario(const sim::HexapodScenario& scenario, const fusion::MachineModel& model);

enum class BootstrapStatus {
  Corrected,         ///< every replica simulated and identified (usable); the correction applied
  SimulationFailed,  ///< a replica's simulation failed (message); nothing corrected
  FitFailed,         ///< a replica's identification was not usable (message); nothing corrected
};
inline constexpr EnumName<BootstrapStatus> kBootstrapStatusNames[] = {
    {BootstrapStatus::Corrected, "corrected"},
    {BootstrapStatus::SimulationFailed, "simulation_failed"},
    {BootstrapStatus::FitFailed, "fit_failed"},
};
HEXAPOSE_ENUM_TABLE(BootstrapStatus, kBootstrapStatusNames, FitFailed);

struct BootstrapResult {
  BootstrapStatus status = BootstrapStatus::FitFailed;
  /// The corrected model (the fit's with theta_bc and sigma_bc on the corrected parameters);
  /// the fit's own when not Corrected.
  fusion::MachineModel model;
  /// The fit's parameter list with estimate = theta_bc, sigma = sigma_bc and
  /// ParameterReport::bootstrap set on every parameter.
  std::vector<ParameterReport> parameters;
  int replicas = 0;
  int iterations = 0;
  std::vector<uint64_t> seeds;
  std::vector<std::string> corrected;  ///< names of the corrected parameters (the fit's observable ones)
  bool time_offset_clamped = false;    ///< the plant's time offset was clamped to [0, 1 / rate]
  double seconds = 0.0;                ///< wall time of the simulations and fits
  std::string message;
};

/// Corrects `fit` (identified from a record of `scenario`, with `prior` and `options`) by
/// `options_b.replicas` replicas of bootstrapScenario(scenario, fit.model) (and, with
/// options_b.iterations > 1, of the corrected models after it). Only the fit's
/// observable parameters in options_b.groups are corrected (the unobservable ones stay at the
/// prior; the bias and spread of the others are still reported); a corrected
/// value that must be >= 0 (MachineModel::isValid) is clamped to 0. Preconditions: fit.usable(),
/// options_b.isValid(), options.isValid().
BootstrapResult bootstrapCorrection(const sim::HexapodScenario& scenario, const IdentifyResult& fit,
                                    const fusion::MachineModel& prior, const IdentifyOptions& options,
                                    const BootstrapOptions& options_b);

}  // namespace hexapose::commission
