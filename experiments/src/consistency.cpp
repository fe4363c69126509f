#include "hexapose/experiments/consistency.hpp"

#include <algorithm>
#include <cmath>

#include "hexapose/experiments/estimate_run.hpp"

namespace hexapose::experiments {

double chiSquareQuantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + z * std::sqrt(a);
  return k * c * c * c;
}

bool ConsistencyOptions::isValid(std::string* why) const {
  if (seeds >= 1 && std::isfinite(z) && z > 0.0) return true;
  if (why != nullptr) *why = "ConsistencyOptions: seeds must be >= 1 and z finite and > 0";
  return false;
}

sim::PlantPriors statedPlantPriors(const fusion::CorrectorOptions& options, const sim::HexapodScenario& scenario) {
  const fusion::MachineModel& m = options.machine;
  const auto relative = [](double sigma, double value) { return value > 0.0 ? sigma / value : 0.0; };
  sim::PlantPriors p;
  for (int k = 0; k < 6; ++k) {
    p.compliance[k] = relative(m.sigma.mass_over_stiffness[k], m.flex.mass_over_stiffness[k]);
    p.damping_time[k] = relative(m.sigma.damping_time[k], m.flex.damping_time[k]);
  }
  for (int j = 0; j < 3; ++j) p.inertia[j] = relative(m.sigma.inertia_over_mass[j], m.flex.inertia_over_mass[j]);
  p.p_p_cg = m.sigma.p_p_cg;
  p.backlash = m.sigma.backlash;
  p.backlash_offset = 0.5 * m.backlash;  // PoseCorrector::reset's prior of the offsets at rest
  p.imu_mount_rotation = m.sigma.mount_rotation;
  p.imu_lever_arm = m.sigma.lever_arm;
  p.imu_time_offset_mean = m.imu.time_offset;
  p.imu_time_offset_sigma = m.sigma.time_offset;
  p.draw_imu = true;
  p.accel_bias_mean = m.imu.accel_bias;
  p.gyro_bias_mean = m.imu.gyro_bias;
  for (int j = 0; j < 3; ++j) {
    // the filter's initial bias sigma covers the constant bias and the Gauss-Markov part the
    // sensor draws per seed (its stationary sigma): the constant part takes the rest
    const double sa = m.sigma.accel_bias[j] > 0.0 ? m.sigma.accel_bias[j] : options.ekf.initial_accel_bias_sigma;
    const double sg = m.sigma.gyro_bias[j] > 0.0 ? m.sigma.gyro_bias[j] : options.ekf.initial_gyro_bias_sigma;
    const double ga = scenario.imu.accelerometer.axis[j].bias_instability;
    const double gg = scenario.imu.gyroscope.axis[j].bias_instability;
    p.accel_bias[j] = std::sqrt(std::max(0.0, sa * sa - ga * ga));
    p.gyro_bias[j] = std::sqrt(std::max(0.0, sg * sg - gg * gg));
  }
  p.accel_scale_misalignment_mean = m.imu.accel_scale_misalignment;
  p.accel_scale_misalignment = m.sigma.accel_scale_misalignment;
  p.gyro_scale_misalignment_mean = m.imu.gyro_scale_misalignment;
  p.gyro_scale_misalignment = m.sigma.gyro_scale_misalignment;
  return p;
}

fusion::CorrectorOptions consistencyCorrectorOptions(const sim::HexapodScenario& scenario, ConsistencyPlant plant) {
  EstimateSetup setup = simulatedSetup(scenario);
  fusion::MachineModel& m = setup.nominal;
  if (plant == ConsistencyPlant::Drawing) {
    m.sigma.mount_rotation.setZero();
    m.sigma.lever_arm.setZero();
    m.sigma.time_offset = 0.0;
  } else if (plant == ConsistencyPlant::Priors) {
    const double period = 1.0 / scenario.sample_rate_hz;
    m.imu.time_offset = 0.5 * period;
    m.sigma.time_offset = 0.25 * period;
  }
  fusion::CorrectorOptions options = estimateCorrectorOptions(setup, EstimateChoices{});
  options.consider_analysis = true;  // the covariance the check judges: the analysis's (estimate unchanged)
  return options;
}

namespace {

struct RunFigures {
  double nees = 0.0, nees_rest = 0.0, nees_moving = 0.0;
  StrutLengths nis = StrutLengths::Zero(), nis_rest = StrutLengths::Zero(), nis_moving = StrutLengths::Zero();
  double rest_fraction = 0.0;
};

/// Mean of `sum` over `count` (0 when nothing was counted).
double meanOf(double sum, int count) { return count > 0 ? sum / count : 0.0; }

bool runOne(const sim::HexapodScenario& plant, const Geometry& geometry, const fusion::CorrectorOptions& options,
            uint64_t seed, std::vector<double>* nees_by_cycle, RunFigures* f, std::string* why) {
  const sim::HexapodRunResult run = sim::runHexapod(plant, seed, 0);
  if (!run.summary.ok()) {
    if (why != nullptr) *why = "simulation failed (seed " + std::to_string(seed) + "): " + run.summary.message;
    return false;
  }
  fusion::PoseCorrector corrector(geometry, options);
  if (corrector.reset(run.imu[0], run.encoders[0], run.T_b_p_commanded[0]) != fusion::CorrectorStatus::Ok) {
    if (why != nullptr) *why = "corrector reset failed (seed " + std::to_string(seed) + ")";
    return false;
  }
  const Pose& T_p_i = corrector.geometry().T_p_i;  // the filter's IMU mount
  const Vec3 p_i_p = T_p_i.inverse().p;
  using namespace fusion::strut_ekf;
  double sum[2] = {0.0, 0.0};
  int cycles[2] = {0, 0};
  StrutLengths nis_sum[2] = {StrutLengths::Zero(), StrutLengths::Zero()};
  Eigen::Matrix<int, 6, 1> nis_count[2] = {Eigen::Matrix<int, 6, 1>::Zero(), Eigen::Matrix<int, 6, 1>::Zero()};
  if (nees_by_cycle->size() < run.imu.size() - 1) nees_by_cycle->resize(run.imu.size() - 1, 0.0);
  for (size_t k = 1; k < run.imu.size(); ++k) {
    fusion::CorrectorOutput out;
    corrector.step(run.imu[k], run.encoders[k], run.T_b_p_commanded[k], &out);
    const Pose& T = run.T_b_p[k];
    Vec6 e;
    e << out.T_b_p_filter.p - T.p, logSO3(T.R.transpose() * out.T_b_p_filter.R);
    // the pose of p from the IMU state: dp_p = dp_i - R_b_i [p_i_p]x dtheta, dphi_p = R_p_i dtheta
    const auto& P = corrector.ekf().analysisCovariance();  // the published one
    Eigen::Matrix<double, 6, kStates> G = Eigen::Matrix<double, 6, kStates>::Zero();
    G.block<3, 3>(0, kPos) = Mat3::Identity();
    G.block<3, 3>(0, kTheta) = -corrector.ekf().state().R_b_i * hat(p_i_p);
    G.block<3, 3>(3, kTheta) = T_p_i.R;
    const Mat66 S = G * P * G.transpose();
    const double nees = e.dot(S.ldlt().solve(e));
    const int phase = out.stationary ? 0 : 1;
    sum[phase] += nees;
    ++cycles[phase];
    (*nees_by_cycle)[k - 1] += nees;
    for (int i = 0; i < 6; ++i) {
      if (!std::isfinite(out.nis_analysis[i])) continue;
      nis_sum[phase][i] += out.nis_analysis[i];
      ++nis_count[phase][i];
    }
  }
  f->nees = meanOf(sum[0] + sum[1], cycles[0] + cycles[1]);
  f->nees_rest = meanOf(sum[0], cycles[0]);
  f->nees_moving = meanOf(sum[1], cycles[1]);
  for (int i = 0; i < 6; ++i) {
    f->nis[i] = meanOf(nis_sum[0][i] + nis_sum[1][i], nis_count[0][i] + nis_count[1][i]);
    f->nis_rest[i] = meanOf(nis_sum[0][i], nis_count[0][i]);
    f->nis_moving[i] = meanOf(nis_sum[1][i], nis_count[1][i]);
  }
  f->rest_fraction = meanOf(cycles[0], cycles[0] + cycles[1]);
  return true;
}

}  // namespace

bool checkConsistency(const sim::HexapodScenario& scenario, const fusion::CorrectorOptions& corrector,
                      const ConsistencyOptions& options, ConsistencyFigures* figures, std::string* why) {
  HEXAPOSE_ENSURE_VALID(options);
  ConsistencyFigures f;
  f.seeds = options.seeds;
  sim::PlantPriors priors = statedPlantPriors(corrector, scenario);
  priors.draw_imu = options.draw_imu;
  if (!options.draw_backlash_offset) priors.backlash_offset.setZero();
  for (int s = 0; s < options.seeds; ++s) {
    const uint64_t seed = options.first_seed + static_cast<uint64_t>(s);
    sim::HexapodScenario plant = scenario;
    if (options.plant == ConsistencyPlant::Priors) {
      plant = sim::drawPlant(scenario, priors, seed);
    } else if (options.plant == ConsistencyPlant::Drawing) {
      plant.as_built = sim::HexapodAsBuilt{};
    }
    RunFigures r;
    if (!runOne(plant, scenario.geometry, corrector, seed, &f.nees_by_cycle, &r, why)) return false;
    const double w = 1.0 / options.seeds;
    f.nees += w * r.nees;
    f.nees_rest += w * r.nees_rest;
    f.nees_moving += w * r.nees_moving;
    f.nis += w * r.nis;
    f.nis_rest += w * r.nis_rest;
    f.nis_moving += w * r.nis_moving;
    f.rest_fraction += w * r.rest_fraction;
  }
  for (double& v : f.nees_by_cycle) v /= options.seeds;
  const double n = options.seeds;
  f.nees_lo = chiSquareQuantile(6.0 * n, -options.z) / n;
  f.nees_hi = chiSquareQuantile(6.0 * n, options.z) / n;
  f.nis_lo = chiSquareQuantile(n, -options.z) / n;
  f.nis_hi = chiSquareQuantile(n, options.z) / n;
  *figures = std::move(f);
  return true;
}

}  // namespace hexapose::experiments
