// hexapose estimate: the whole pipeline on a simulated experiment. The plant and sensors of
// a hexapod scenario are simulated (imu/sim), then every sample goes through the
// controller's PoseCorrector: strapdown -> IMU-seeded FK of the encoder lengths -> EKF fusion
// -> pose error -> strut corrections. Prints the TCP error table against the truth.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "common.hpp"
#include "hexapose/fusion/pipeline.hpp"
#include "hexapose/io/csv.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"
#include "subcommand.hpp"

namespace hexapose::apps {
namespace {

struct EstimateOptions {
  std::string scenario = configPath("scenarios/hexapod-100mm.yaml");
  std::string out;
  std::string sensor;
  long long seed = -1;
  double strut_sigma = fusion::CorrectorOptions{}.strut_length_sigma;
};

void writeEstimate(const std::string& path, const sim::HexapodRunResult& run, const fusion::PipelineResult& result,
                   const Geometry& g) {
  auto columns = poseColumns();
  for (const char* c : {"status", "fk_iterations", "fk_seed_fallback", "tcp_err_x", "tcp_err_y", "tcp_err_z", "dl1",
                        "dl2", "dl3", "dl4", "dl5", "dl6"}) {
    columns.emplace_back(c);
  }
  io::CsvWriter out(path, columns,
                    {"hexapose estimate: fused platform pose q_b_p (m), TCP error against the simulated truth (m), "
                     "strut corrections dl to add to the commanded lengths (m)"});
  for (size_t k = 0; k < result.samples.size(); ++k) {
    const fusion::CorrectorOutput& o = result.samples[k].output;
    const Eigen::Quaterniond q = o.T_b_p_fused.quaternion();
    const Vec3 e = o.p_b_tcp - run.T_b_p[k + 1].act(g.p_p_tcp);
    out << o.t << o.T_b_p_fused.p.x() << o.T_b_p_fused.p.y() << o.T_b_p_fused.p.z() << q.w() << q.x() << q.y() << q.z();
    out.text(fusion::toString(result.samples[k].status))
        << static_cast<double>(o.fk.iterations) << (o.fk_used_fallback ? 1.0 : 0.0) << e.x() << e.y() << e.z();
    for (int i = 0; i < 6; ++i) out << o.strut_corrections[i];
    out.endRow();
  }
  out.close();
}

int runEstimate(const EstimateOptions& o) {
  const io::ScenarioConfig config = io::loadScenario(o.scenario);
  if (!config.hexapod) {
    throw io::InputError(o.scenario + ": key 'kind': estimate needs a hexapod scenario (kind: hexapod)");
  }
  sim::HexapodScenario scenario = *config.hexapod;
  if (!o.sensor.empty()) {
    const io::SensorConfig sensor = io::loadSensor(o.sensor);
    if (!sensor.six_axis) throw io::InputError(o.sensor + ": key 'kind': --sensor needs a six-axis-imu");
    scenario.imu = sensor.imu;
    std::string why;
    if (!scenario.isValid(&why)) throw io::InputError(o.sensor + ": " + why);
  }
  const uint64_t seed = o.seed >= 0 ? static_cast<uint64_t>(o.seed) : config.seed;
  const sim::HexapodRunResult run = sim::runHexapod(scenario, seed, 0);
  if (!run.summary.ok()) {
    std::fprintf(stderr, "hexapose estimate: simulation failed: %s\n", run.summary.message.c_str());
    return 1;
  }
  fusion::CorrectorOptions options;
  options.ekf = fusion::ekfOptionsFromImuModel(scenario.imu, scenario.sample_rate_hz);
  options.strut_length_sigma = o.strut_sigma;
  std::string why;
  if (!options.isValid(&why)) throw io::InputError("--strut-sigma: " + why);

  const fusion::ExperimentData data{run.imu, run.encoders, run.T_b_p_commanded};
  const auto start = std::chrono::steady_clock::now();
  const fusion::PipelineResult result = fusion::runPipeline(scenario.geometry, options, data);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!result.ok()) {
    std::fprintf(stderr, "hexapose estimate: %s\n", result.message.c_str());
    return 1;
  }
  const auto table = fusion::errorTable(scenario.geometry, result, run.T_b_p, run.T_b_p_commanded);

  std::printf("hexapose estimate: scenario %s, IMU %s, seed %llu, %zu samples at %.0f Hz, geometry %s\n",
              config.name.c_str(), (o.sensor.empty() ? config.sensor_path : o.sensor).c_str(),
              static_cast<unsigned long long>(seed), run.t.size(), scenario.sample_rate_hz,
              scenario.geometry.name.c_str());
  std::printf("TCP error against the simulated truth (the struts flex; the encoders cannot see it):\n\n");
  std::printf("| %-38s | %12s | %12s | %13s | %13s | %8s |\n", "estimate", "pos RMS [um]", "pos max [um]",
              "rot RMS [urad]", "rot max [urad]", "FK iter");
  std::printf("|%s|%s|%s|%s|%s|%s|\n", std::string(40, '-').c_str(), std::string(14, '-').c_str(),
              std::string(14, '-').c_str(), std::string(15, '-').c_str(), std::string(15, '-').c_str(),
              std::string(10, '-').c_str());
  for (const auto& r : table) {
    char iterations[16] = "-";
    if (r.mean_fk_iterations >= 0) std::snprintf(iterations, sizeof iterations, "%.2f", r.mean_fk_iterations);
    std::printf("| %-38s | %12.2f | %12.2f | %13.2f | %13.2f | %8s |\n", r.estimate.c_str(), r.position_rms * 1e6,
                r.position_max * 1e6, r.rotation_rms * 1e6, r.rotation_max * 1e6, iterations);
  }
  double max_correction = 0.0;
  for (const auto& s : result.samples) {
    max_correction = std::max(max_correction, s.output.strut_corrections.cwiseAbs().maxCoeff());
  }
  std::printf("\ncorrector statuses:");
  for (int s = 0; s < 6; ++s) {
    if (result.status_counts[s] > 0) {
      std::printf(" %s %d", fusion::toString(static_cast<fusion::CorrectorStatus>(s)), result.status_counts[s]);
    }
  }
  std::printf(
      "\nlargest strut correction fed back: %.2f um; corrector step %.2f us per sample (wall clock, this "
      "run, including the encoder-only and IMU-only references)\n",
      max_correction * 1e6, seconds / static_cast<double>(result.samples.size()) * 1e6);
  if (!o.out.empty()) {
    std::filesystem::create_directories(o.out);
    writeEstimate(o.out + "/estimate.csv", run, result, scenario.geometry);
    std::printf("wrote %s/estimate.csv\n", o.out.c_str());
  }
  const int not_ok = static_cast<int>(result.samples.size()) - result.status_counts[0];
  return not_ok > 0 && result.status_counts[static_cast<int>(fusion::CorrectorStatus::NonFinite)] > 0 ? 1 : 0;
}

Runner setup(CLI::App& sub) {
  auto o = std::make_shared<EstimateOptions>();
  sub.add_option("--scenario", o->scenario, "hexapod scenario YAML (kind: hexapod)")->capture_default_str();
  sub.add_option("--sensor", o->sensor, "six-axis IMU YAML replacing the scenario's (compare IMU grades)");
  sub.add_option("--seed", o->seed, "random seed of the simulated sensors (default: the scenario's)");
  sub.add_option("--out", o->out, "folder for estimate.csv (fused pose, TCP error, strut corrections)");
  sub.add_option("--strut-sigma", o->strut_sigma,
                 "1-sigma of a measured strut length as a measure of the true strut [m] (encoder + unseen compliance)")
      ->capture_default_str();
  return [o] { return runEstimate(*o); };
}

const bool registered = registerSubcommand(
    {"estimate",
     "The whole pipeline on a simulated hexapod experiment: IMU strapdown seeds the FK of the encoder lengths, EKF "
     "fusion, pose error and strut corrections; prints the TCP error table [um, urad]",
     setup});

}  // namespace
}  // namespace hexapose::apps
