// Monte-Carlo consistency of the per-strut estimator (issue 8): over N seeds of a scenario,
// the average NEES of the 6-D platform pose error (position of p in b, attitude in p) against
// the filter's own covariance, and the average NIS of each strut's scalar update, each with
// its two-sided 95 % chi-square band for the mean of N independent runs. A consistent filter
// has mean NEES 6 and mean NIS 1 inside those bands.
//
//   consistency_benchmark [--scenario FILE] [--sensor FILE] [--seeds N] [--as-built]
//
// By default the plant is built exactly to the drawing (the scenario's as_built deviations
// dropped) and the machine model is the drawing's, with the priors of what such a plant does
// not have (IMU mount, lever arm, time offset) set to zero: the check is of the filter's noise
// model, not of the drawing. --as-built keeps the plant file's deviations and the honest
// priors (the shipped situation). Prints the figures; asserts nothing (a tool, not a test).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "hexapose/fusion/pipeline.hpp"
#include "hexapose/fusion/pose_corrector.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"
#include "hexapose/sim/hexapod.hpp"

using namespace hexapose;

namespace {

/// Wilson-Hilferty approximation of the chi-square quantile with k degrees of freedom.
double chiSquareQuantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + z * std::sqrt(a);
  return k * c * c * c;
}

struct RunFigures {
  double nees_mean = 0.0;                        ///< over the cycles of one run
  StrutLengths nis_mean = StrutLengths::Zero();  ///< per strut, over its updates
  Eigen::Matrix<int, 6, 1> nis_count = Eigen::Matrix<int, 6, 1>::Zero();
  int cycles = 0;
};

RunFigures runOne(const sim::HexapodScenario& scenario, uint64_t seed, bool drawing_priors) {
  RunFigures f;
  const sim::HexapodRunResult run = sim::runHexapod(scenario, seed, 0);
  if (!run.summary.ok()) {
    std::fprintf(stderr, "consistency_benchmark: simulation failed: %s\n", run.summary.message.c_str());
    std::exit(1);
  }
  const sim::HexapodNominal d = scenario.nominal();
  fusion::CorrectorOptions options;
  options.ekf = fusion::ekfOptionsFromImuModel(scenario.imu, scenario.sample_rate_hz);
  options.imu_delay = fusion::imuGroupDelay(scenario.imu, scenario.sample_rate_hz);
  options.accel_range = scenario.imu.accelerometer.range;
  options.gyro_range = scenario.imu.gyroscope.range;
  options.machine = fusion::nominalMachineModel(d.platform_mass, d.platform_inertia, d.strut_stiffness, d.strut_damping,
                                                d.encoder_backlash, d.T_p_i.p);
  options.machine.sag = {d.sag_mass, d.sag_stiffness};
  if (drawing_priors) {
    options.machine.sigma.mount_rotation.setZero();
    options.machine.sigma.lever_arm.setZero();
    options.machine.sigma.time_offset = 0.0;
  }
  options.strut_length_sigma = d.encoder_resolution / std::sqrt(12.0);
  fusion::PoseCorrector corrector(scenario.geometry, options);
  if (corrector.reset(run.imu[0], run.encoders[0], run.T_b_p_commanded[0]) != fusion::CorrectorStatus::Ok) {
    std::fprintf(stderr, "consistency_benchmark: reset failed (seed %llu)\n", static_cast<unsigned long long>(seed));
    std::exit(1);
  }
  const Pose T_i_p = scenario.geometry.T_p_i.inverse();
  double nees_sum = 0.0;
  for (size_t k = 1; k < run.imu.size(); ++k) {
    fusion::CorrectorOutput out;
    corrector.step(run.imu[k], run.encoders[k], run.T_b_p_commanded[k], &out);
    const Pose& T = run.T_b_p[k];
    Vec6 e;
    e << out.T_b_p_filter.p - T.p, logSO3(T.R.transpose() * out.T_b_p_filter.R);
    // the pose of p from the IMU state: dp_p = dp_i - R_b_i [p_i_p]x dtheta, dphi_p = R_p_i dtheta
    const auto& P = corrector.ekf().covariance();
    Eigen::Matrix<double, 6, fusion::strut_ekf::kStates> G =
        Eigen::Matrix<double, 6, fusion::strut_ekf::kStates>::Zero();
    G.block<3, 3>(0, fusion::strut_ekf::kPos) = Mat3::Identity();
    G.block<3, 3>(0, fusion::strut_ekf::kTheta) = -corrector.ekf().state().R_b_i * hat(T_i_p.p);
    G.block<3, 3>(3, fusion::strut_ekf::kTheta) = scenario.geometry.T_p_i.R;
    const Eigen::Matrix<double, 6, 6> S = G * P * G.transpose();
    nees_sum += e.dot(S.ldlt().solve(e));
    ++f.cycles;
    for (int i = 0; i < 6; ++i) {
      if (!std::isfinite(out.nis[i])) continue;
      f.nis_mean[i] += out.nis[i];
      ++f.nis_count[i];
    }
  }
  f.nees_mean = nees_sum / f.cycles;
  for (int i = 0; i < 6; ++i) f.nis_mean[i] /= std::max(1, f.nis_count[i]);
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenario_path = HEXAPOSE_SOURCE_DIR "/config/scenarios/hexapod-100mm.yaml";
  std::string sensor;
  int seeds = 50;
  bool as_built = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--scenario" && i + 1 < argc) {
      scenario_path = argv[++i];
    } else if (a == "--sensor" && i + 1 < argc) {
      sensor = argv[++i];
    } else if (a == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (a == "--as-built") {
      as_built = true;
    } else if (a.rfind("--benchmark_min_time", 0) == 0) {
      seeds = 2;  // the brief CI run: two seeds, the same code path
    } else {
      std::fprintf(stderr,
                   "consistency_benchmark: unknown argument '%s'\nusage: consistency_benchmark [--scenario FILE] "
                   "[--sensor FILE] [--seeds N] [--as-built]\n",
                   a.c_str());
      return 2;
    }
  }
  if (seeds < 1) {
    std::fprintf(stderr, "consistency_benchmark: --seeds must be >= 1\n");
    return 2;
  }
  try {
    io::ScenarioConfig config = io::loadScenario(scenario_path);
    if (!config.hexapod) {
      std::fprintf(stderr, "consistency_benchmark: %s: key 'kind': needs a hexapod scenario\n", scenario_path.c_str());
      return 2;
    }
    if (!sensor.empty()) io::replaceSensor(&config, sensor);
    sim::HexapodScenario scenario = *config.hexapod;
    if (!as_built) scenario.as_built = sim::HexapodAsBuilt{};
    double nees = 0.0;
    StrutLengths nis = StrutLengths::Zero();
    for (int s = 0; s < seeds; ++s) {
      const RunFigures f = runOne(scenario, static_cast<uint64_t>(s + 1), !as_built);
      nees += f.nees_mean / seeds;
      nis += f.nis_mean / seeds;
    }
    // band of the mean of `seeds` runs: chi2(m n, q) / n (each run's time average taken as
    // one draw of its dimension m: a stated approximation, the cycles of a run are correlated)
    const double z = 1.959964;
    const double nees_lo = chiSquareQuantile(6.0 * seeds, -z) / seeds,
                 nees_hi = chiSquareQuantile(6.0 * seeds, z) / seeds;
    const double nis_lo = chiSquareQuantile(seeds, -z) / seeds, nis_hi = chiSquareQuantile(seeds, z) / seeds;
    std::printf("consistency of the estimator: %s, IMU %s, %d seeds, plant %s\n", config.name.c_str(),
                config.sensor_path.c_str(), seeds,
                as_built ? "as built (plant file), honest priors" : "built to the drawing, drawing-exact priors");
    std::printf("mean NEES (6-D pose)  %8.3f   95 %% band [%.3f, %.3f]  %s\n", nees, nees_lo, nees_hi,
                nees >= nees_lo && nees <= nees_hi ? "inside" : "OUTSIDE");
    for (int i = 0; i < 6; ++i) {
      std::printf("mean NIS strut %d      %8.3f   95 %% band [%.3f, %.3f]  %s\n", i + 1, nis[i], nis_lo, nis_hi,
                  nis[i] >= nis_lo && nis[i] <= nis_hi ? "inside" : "OUTSIDE");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consistency_benchmark: %s\n", e.what());
    return 2;
  }
  return 0;
}
