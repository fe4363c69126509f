#include "hexapose/commission/bootstrap.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <tuple>
#include <utility>

#include "hexapose/commission/simulated.hpp"
#include "hexapose/core/ensure.hpp"

namespace hexapose::commission {
namespace {

/// Parameters MachineModel::isValid wants >= 0 (by their flat names' block).
std::string groupOf(const std::string& name) { return name.substr(0, name.find('[')); }

bool nonNegative(const std::string& name) {
  for (const char* block : {"mass_over_stiffness[", "inertia_over_mass[", "strut_damping[", "backlash["})
    if (name.rfind(block, 0) == 0) return true;
  return false;
}

}  // namespace

bool BootstrapOptions::isValid(std::string* why) const {
  if (replicas < 2) {
    if (why != nullptr)
      *why = "replicas: expected at least 2 (the replicas' spread needs two), got " + std::to_string(replicas);
    return false;
  }
  if (iterations < 1) {
    if (why != nullptr) *why = "iterations: expected at least 1, got " + std::to_string(iterations);
    return false;
  }
  const std::vector<std::string> known = bootstrapGroups();
  for (const std::string& g : groups) {
    if (std::find(known.begin(), known.end(), g) == known.end()) {
      if (why != nullptr) {
        std::string list;
        for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
        *why = "unknown parameter group '" + g + "' (allowed: " + list + ")";
      }
      return false;
    }
  }
  return true;
}

std::vector<std::string> bootstrapGroups() {
  std::vector<std::string> out;
  for (const ParameterReport& p : flattenModel(fusion::MachineModel{})) {
    const std::string g = groupOf(p.name);
    if (std::find(out.begin(), out.end(), g) == out.end()) out.push_back(g);
  }
  return out;
}

uint64_t bootstrapSeed(uint64_t seed, int replica) {
  // splitmix64 of (seed, replica): distinct streams, never the run's own seed for a usable seed.
  uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (static_cast<uint64_t>(replica) + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return z == seed ? z + 1 : z;
}

sim::HexapodScenario bootstrapScenario(const sim::HexapodScenario& scenario, const fusion::MachineModel& model) {
  sim::HexapodScenario s = scenario;
  const sim::HexapodNominal n = scenario.nominal();
  sim::HexapodAsBuilt ab;  // nothing of the scenario's truth
  ab.platform_mass = n.platform_mass;
  for (int k = 0; k < 6; ++k) {
    const double k_k = n.platform_mass / model.flex.mass_over_stiffness[k];
    ab.stiffness_factor[k] = k_k / n.strut_stiffness;
    ab.damping_factor[k] = n.strut_damping > 0.0 ? model.flex.damping_time[k] * k_k / n.strut_damping : 0.0;
  }
  ab.platform_inertia = model.flex.inertia_over_mass * n.platform_mass;
  ab.p_p_cg = model.flex.p_p_cg;
  ab.backlash = model.backlash;
  ab.imu_mount_rotation = model.imu.mount_rotation;
  ab.imu_lever_arm_error = model.imu.lever_arm - n.T_p_i.p;
  ab.imu_time_offset = std::clamp(model.imu.time_offset, 0.0, 1.0 / scenario.sample_rate_hz);
  s.as_built = ab;
  // The sensor file's random errors; the deterministic ones the model's (trueMachineModel's
  // map read backwards: mount = as_built + the accelerometer's own, S_g less the two sensors'
  // relative mount, both own mounts 0 here).
  for (auto [sensor, bias, S] :
       {std::tuple{&s.imu.accelerometer, &model.imu.accel_bias, &model.imu.accel_scale_misalignment},
        std::tuple{&s.imu.gyroscope, &model.imu.gyro_bias, &model.imu.gyro_scale_misalignment}}) {
    for (int k = 0; k < 3; ++k) {
      imu::AxisErrors& a = sensor->axis[k];
      a.bias = (*bias)[k];
      a.drift_c0 = 0.0;
      a.drift_c1 = 0.0;
    }
    sensor->scale_misalignment = *S;
    sensor->mount_rotation.setZero();
  }
  return s;
}

BootstrapResult bootstrapCorrection(const sim::HexapodScenario& scenario, const IdentifyResult& fit,
                                    const fusion::MachineModel& prior, const IdentifyOptions& options,
                                    const BootstrapOptions& ob) {
  HEXAPOSE_ENSURE(fit.usable(), "bootstrapCorrection: the fit must be usable");
  HEXAPOSE_ENSURE(ob.isValid(nullptr), "bootstrapCorrection: invalid BootstrapOptions");
  const auto start = std::chrono::steady_clock::now();
  BootstrapResult out;
  out.model = fit.model;
  out.parameters = fit.parameters;
  out.replicas = ob.replicas;
  out.iterations = ob.iterations;
  IdentifyOptions o = options;
  o.progress = false;
  // A replica's estimate is all the correction reads: no covariance (the same estimate, without
  // the 1-3 s of the information and the sandwich per 60 s fit).
  o.covariance = false;
  const size_t P = fit.parameters.size();
  const int N = ob.replicas;
  for (int r = 0; r < N; ++r) out.seeds.push_back(bootstrapSeed(ob.seed, r));

  fusion::MachineModel at = fit.model;  // where the bias is estimated: theta_hat, then theta_j
  fusion::MachineModel model;           // the last iteration's correction
  std::vector<ParameterReport> parameters;
  std::vector<std::string> corrected;
  for (int iteration = 0; iteration < ob.iterations; ++iteration) {
    const sim::HexapodScenario plant = bootstrapScenario(scenario, at);
    out.time_offset_clamped = out.time_offset_clamped || plant.as_built.imu_time_offset != at.imu.time_offset;
    std::vector<std::vector<double>> errors(P);  // theta*_r - theta_r per parameter
    for (int r = 0; r < N; ++r) {
      const uint64_t seed = out.seeds[static_cast<size_t>(r)];
      const std::string which = "iteration " + std::to_string(iteration + 1) + ", replica " + std::to_string(r + 1) +
                                " (seed " + std::to_string(seed) + ")";
      const sim::HexapodRunResult run = sim::runHexapod(plant, seed, 0);
      if (!run.summary.ok()) {
        out.status = BootstrapStatus::SimulationFailed;
        out.message = which + ": the simulation failed: " + run.summary.message;
        return out;
      }
      const CommissioningRecord record = recordFromRun(run, plant.geometry);
      const std::vector<ParameterReport> truth =
          flattenModel(trueMachineModel(plant, recordMeanBias(run, o.imu_decimation)));
      const IdentifyResult replica = identifyMachine(record, prior, o);
      if (!replica.usable() || replica.parameters.size() != P) {
        out.status = BootstrapStatus::FitFailed;
        out.message = which + ": the identification failed: " + replica.message;
        return out;
      }
      for (size_t i = 0; i < P; ++i) errors[i].push_back(replica.parameters[i].fitted - truth[i].estimate);
    }

    // theta_{j+1} = theta_hat - b_hat(theta_j), from the fit's list each time; `out` keeps the
    // fit's until every iteration succeeded.
    model = fit.model;
    parameters = fit.parameters;
    corrected.clear();
    for (size_t i = 0; i < P; ++i) {
      ParameterReport& p = parameters[i];
      double mean = 0.0;
      for (double e : errors[i]) mean += e;
      mean /= N;
      double ss = 0.0;
      for (double e : errors[i]) ss += (e - mean) * (e - mean);
      const double spread = std::sqrt(ss / (N - 1));
      ParameterReport::Bootstrap b;
      b.fit_estimate = p.estimate;
      b.fit_sigma = p.sigma;
      b.bias = mean;
      b.spread = spread;
      b.corrected = p.observable && (ob.groups.empty() ||
                                     std::find(ob.groups.begin(), ob.groups.end(), groupOf(p.name)) != ob.groups.end());
      if (b.corrected) {
        p.estimate -= mean;
        if (nonNegative(p.name)) p.estimate = std::max(p.estimate, 0.0);
        p.sigma = std::sqrt(p.sigma * p.sigma + spread * spread / N);
        setFlatParameter(&model, i, p.estimate, p.sigma);
        corrected.push_back(p.name);
      }
      p.bootstrap = b;
    }
    at = model;
  }
  out.model = std::move(model);
  out.parameters = std::move(parameters);
  out.corrected = std::move(corrected);
  out.status = BootstrapStatus::Corrected;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace hexapose::commission
