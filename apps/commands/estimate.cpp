// hexapose estimate: the whole pipeline on one experiment. Either a hexapod scenario is
// simulated (imu/sim: plant and sensors), or recorded files are read (IMU, encoders,
// commanded lengths, optionally the truth). Every sample then goes through the controller's
// PoseCorrector: strapdown -> IMU-seeded FK of the encoder lengths -> EKF fusion -> pose
// error -> strut corrections. With a truth it prints the TCP error table.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "closed_loop.hpp"
#include "common.hpp"
#include "hexapose/fusion/pipeline.hpp"
#include "hexapose/io/csv.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "hexapose/io/machine_yaml.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"
#include "subcommand.hpp"

namespace hexapose::apps {
namespace {

struct EstimateOptions {
  std::string scenario;
  std::string imu, encoders, commanded, truth;
  std::string geometry = configPath("hexapods/machine-tool.yaml");
  std::string out;
  std::string sensor;
  long long seed = -1;
  double rate_hz = 0.0;
  double strut_sigma = 0.0;  ///< 0: the encoder's resolution / sqrt(12) (or the default without a flex model)
  double platform_mass = 0.0;
  double strut_stiffness = 0.0;
  bool no_compliance = false;
  std::string machine;  ///< machine file (hexapose commission); default: the nominal model
  std::string json;     ///< error table as JSON
};

/// One experiment, from a simulation or from files.
struct Experiment {
  std::string description;
  Geometry geometry;
  imu::ImuModel imu_model;
  double rate_hz = 0.0;
  std::vector<imu::ImuSample> imu;
  std::vector<StrutLengths> encoders;
  std::vector<Pose> commanded;
  std::optional<std::vector<Pose>> truth;
  /// What a user knows without commissioning (the drawing): the nominal machine model;
  /// flex disabled when nothing is known.
  fusion::MachineModel nominal;
  double encoder_resolution = 0.0;  ///< [m], 0 = unknown
};

Experiment simulated(const EstimateOptions& o) {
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
  sim::HexapodRunResult run = sim::runHexapod(scenario, seed, 0);
  if (!run.summary.ok()) throw std::runtime_error("simulation failed: " + run.summary.message);
  Experiment e;
  char text[512];
  std::snprintf(text, sizeof text, "scenario %s (simulated), IMU %s, seed %llu", config.name.c_str(),
                (o.sensor.empty() ? config.sensor_path : o.sensor).c_str(), static_cast<unsigned long long>(seed));
  e.description = text;
  e.geometry = scenario.geometry;
  e.imu_model = scenario.imu;
  e.rate_hz = scenario.sample_rate_hz;
  e.imu = std::move(run.imu);
  e.encoders = std::move(run.encoders);
  e.commanded = std::move(run.T_b_p_commanded);
  e.truth = std::move(run.T_b_p);
  // The drawing's values (HexapodScenario::nominal()), never the simulated as-built truth.
  const sim::HexapodNominal drawing = scenario.nominal();
  e.nominal = fusion::nominalMachineModel(drawing.platform_mass, drawing.platform_inertia, drawing.strut_stiffness,
                                          drawing.strut_damping, drawing.encoder_backlash, drawing.T_p_i.p);
  e.nominal.sag = {drawing.sag_mass, drawing.sag_stiffness};
  e.encoder_resolution = drawing.encoder_resolution;
  return e;
}

Experiment recorded(const EstimateOptions& o) {
  if (o.imu.empty() || o.encoders.empty() || o.commanded.empty() || o.sensor.empty()) {
    throw io::InputError("without --scenario, estimate needs --imu, --encoders, --commanded and --sensor");
  }
  Experiment e;
  e.geometry = io::loadGeometry(o.geometry);
  const io::SensorConfig sensor = io::loadSensor(o.sensor);
  if (!sensor.six_axis) throw io::InputError(o.sensor + ": key 'kind': --sensor needs a six-axis-imu");
  e.imu_model = sensor.imu;
  TimedImu imu = readImuCsv(o.imu);
  const TimedLengths encoders = readLengthsCsv(o.encoders);
  const TimedLengths commanded = readLengthsCsv(o.commanded);
  std::vector<double> t;
  for (const auto& s : imu.samples) t.push_back(s.t);
  requireSameTimes(t, o.imu, encoders.t, encoders.lines, o.encoders);
  requireSameTimes(t, o.imu, commanded.t, commanded.lines, o.commanded);
  if (t.size() < 2) throw io::InputError(o.imu + ": need at least 2 samples");
  e.rate_hz = static_cast<double>(t.size() - 1) / (t.back() - t.front());
  // Commanded lengths -> commanded poses, each FK seeded by the previous (home first).
  Pose seed = e.geometry.T_b_p_home;
  for (size_t i = 0; i < commanded.lengths.size(); ++i) {
    Pose T;
    const FkSummary s = forwardKinematics(e.geometry, commanded.lengths[i], seed, &T);
    if (!s.converged()) {
      io::throwAt(o.commanded, commanded.lines[i],
                  std::string("commanded lengths reach no pose (forward kinematics: ") + toString(s.status) + ")");
    }
    e.commanded.push_back(T);
    seed = T;
  }
  if (!o.truth.empty()) {
    const TimedPoses truth = readPoseCsv(o.truth);
    requireSameTimes(t, o.imu, truth.t, truth.lines, o.truth);
    e.truth = truth.T_b_p;
  }
  e.imu = std::move(imu.samples);
  e.encoders = encoders.lengths;
  e.description = "recorded files " + o.imu + ", " + o.encoders + ", IMU " + o.sensor;
  if (o.platform_mass > 0.0 && o.strut_stiffness > 0.0) {
    e.nominal =
        fusion::nominalMachineModel(o.platform_mass, Vec3::Zero(), o.strut_stiffness, 0.0, 0.0, e.geometry.T_p_i.p);
  }
  return e;
}

void writeEstimate(const std::string& path, const Experiment& e, const fusion::PipelineResult& result,
                   const std::string& machine_source) {
  auto columns = poseColumns();
  for (const char* c : {"status", "fk_iterations", "fk_seed_fallback", "dl1", "dl2", "dl3", "dl4", "dl5", "dl6"}) {
    columns.emplace_back(c);
  }
  if (e.truth) {
    for (const char* c : {"tcp_err_x", "tcp_err_y", "tcp_err_z"}) columns.emplace_back(c);
  }
  std::vector<std::string> comments = {
      "hexapose estimate: fused platform pose q_b_p (m), status of the corrector and its integrity monitor "
      "(encoder_fallback: the encoder FK plus a bounded correction), strut corrections dl to add to the commanded "
      "lengths (m), TCP error against the truth (m) when a truth is given"};
  for (std::string& line : fusion::estimateSummaryLines(result, machine_source)) comments.push_back(std::move(line));
  io::CsvWriter out(path, columns, comments);
  for (size_t k = 0; k < result.samples.size(); ++k) {
    const fusion::CorrectorOutput& o = result.samples[k].output;
    const Eigen::Quaterniond q = o.T_b_p_fused.quaternion();
    out << o.t << o.T_b_p_fused.p.x() << o.T_b_p_fused.p.y() << o.T_b_p_fused.p.z() << q.w() << q.x() << q.y() << q.z();
    out.text(fusion::toString(result.samples[k].status))
        << static_cast<double>(o.fk.iterations) << (o.fk_used_fallback ? 1.0 : 0.0);
    for (int i = 0; i < 6; ++i) out << o.strut_corrections[i];
    if (e.truth) {
      const Vec3 err = o.p_b_tcp - (*e.truth)[k + 1].act(e.geometry.p_p_tcp);
      out << err.x() << err.y() << err.z();
    }
    out.endRow();
  }
  out.close();
}

void printTable(const std::vector<fusion::ErrorRow>& table) {
  std::printf("TCP error against the truth:\n\n");
  std::printf("| %-38s | %12s | %12s | %14s | %14s | %7s |\n", "estimate", "pos RMS [um]", "pos max [um]",
              "rot RMS [urad]", "rot max [urad]", "FK iter");
  std::printf("|%s|%s|%s|%s|%s|%s|\n", std::string(40, '-').c_str(), std::string(14, '-').c_str(),
              std::string(14, '-').c_str(), std::string(16, '-').c_str(), std::string(16, '-').c_str(),
              std::string(9, '-').c_str());
  for (const auto& r : table) {
    char iterations[16] = "-";
    if (r.mean_fk_iterations >= 0) std::snprintf(iterations, sizeof iterations, "%.2f", r.mean_fk_iterations);
    std::printf("| %-38s | %12.2f | %12.2f | %14.2f | %14.2f | %7s |\n", r.estimate.c_str(), r.position_rms * 1e6,
                r.position_max * 1e6, r.rotation_rms * 1e6, r.rotation_max * 1e6, iterations);
  }
}

int runEstimate(const EstimateOptions& o) {
  if (o.platform_mass < 0.0 || o.strut_stiffness < 0.0) {
    throw io::InputError("--platform-mass and --strut-stiffness must be >= 0");
  }
  if (o.strut_sigma < 0.0) throw io::InputError("--strut-sigma must be > 0");
  Experiment e = o.scenario.empty() ? recorded(o) : simulated(o);
  fusion::CorrectorOptions options;
  options.ekf = fusion::ekfOptionsFromImuModel(e.imu_model, e.rate_hz);
  options.imu_delay = fusion::imuGroupDelay(e.imu_model, e.rate_hz);
  options.accel_range = e.imu_model.accelerometer.range;
  options.gyro_range = e.imu_model.gyroscope.range;
  options.machine = o.machine.empty() ? e.nominal : io::loadMachine(o.machine);
  if (o.no_compliance) options.machine = fusion::MachineModel{};  // no flex, sag or backlash model
  if (o.strut_sigma > 0.0) {
    options.strut_length_sigma = o.strut_sigma;
  } else if (options.machine.flex.enabled() && e.encoder_resolution > 0.0) {
    options.strut_length_sigma = e.encoder_resolution / std::sqrt(12.0);
  }
  std::string why;
  if (!options.isValid(&why)) throw io::InputError((o.machine.empty() ? "estimate options: " : o.machine + ": ") + why);

  const fusion::ExperimentData data{e.imu, e.encoders, e.commanded};
  const auto start = std::chrono::steady_clock::now();
  fusion::PipelineResult result = fusion::runPipeline(e.geometry, options, data);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!result.ok()) {
    std::fprintf(stderr, "hexapose estimate: %s\n", result.message.c_str());
    return 1;
  }
  std::vector<fusion::ErrorRow> table;
  if (e.truth) table = fusion::errorTable(e.geometry, result, *e.truth, e.commanded, e.rate_hz);
  std::printf("hexapose estimate: %s; %zu samples at %.0f Hz, geometry %s\n", e.description.c_str(), e.imu.size(),
              e.rate_hz, e.geometry.name.c_str());
  const fusion::MachineModel& m = options.machine;
  if (m.flex.enabled()) {
    std::printf("machine model: %s (mean mass/stiffness %.3g s^2, strut sigma %.3g m)\n", m.source.c_str(),
                m.flex.mass_over_stiffness.mean(), options.strut_length_sigma);
  } else {
    std::printf("machine model: none (no flex model; strut sigma %.3g m)\n", options.strut_length_sigma);
  }
  if (e.truth) printTable(table);
  double max_correction = 0.0;
  for (const auto& s : result.samples) {
    max_correction = std::max(max_correction, s.output.strut_corrections.cwiseAbs().maxCoeff());
  }
  std::printf("\ncorrector statuses:");
  for (int s = 0; s < fusion::kCorrectorStatusCount; ++s) {
    if (result.status_counts[s] > 0) {
      std::printf(" %s %d", fusion::toString(static_cast<fusion::CorrectorStatus>(s)), result.status_counts[s]);
    }
  }
  std::printf(
      "\nlargest strut correction fed back: %.2f um; %.1f us per sample (wall clock, with the encoder-only and "
      "IMU-only references; the controller's step alone: tests/benchmarks/corrector_benchmark)\n",
      max_correction * 1e6, seconds / static_cast<double>(result.samples.size()) * 1e6);
  if (!o.out.empty()) {
    std::filesystem::create_directories(o.out);
    writeEstimate(o.out + "/estimate.csv", e, result, options.machine.flex.enabled() ? options.machine.source : "none");
    std::printf("wrote %s/estimate.csv\n", o.out.c_str());
  }
  if (!o.json.empty()) {
    if (!e.truth) throw io::InputError("--json needs a truth (a simulated scenario or --truth)");
    std::FILE* f = std::fopen(o.json.c_str(), "w");
    if (f == nullptr) throw io::InputError(o.json + ": cannot open for writing");
    const std::string text = fusion::errorTableJson(table);
    std::fputs(text.c_str(), f);
    std::fclose(f);
    std::printf("wrote %s\n", o.json.c_str());
  }
  return result.status_counts[static_cast<int>(fusion::CorrectorStatus::NonFinite)] > 0 ? 1 : 0;
}

Runner setup(CLI::App& sub) {
  auto o = std::make_shared<EstimateOptions>();
  sub.add_option("--scenario", o->scenario, "simulate this hexapod scenario YAML (kind: hexapod)");
  sub.add_option("--imu", o->imu, "recorded six-axis IMU CSV t,ax,ay,az,wx,wy,wz (s, m/s^2, rad/s)");
  sub.add_option("--encoders", o->encoders, "recorded encoder lengths CSV t,l1..l6 (s, m), same times as --imu");
  sub.add_option("--commanded", o->commanded, "commanded lengths CSV t,l1..l6 (s, m), same times as --imu");
  sub.add_option("--truth", o->truth, "optional reference poses CSV t,x,y,z,qw,qx,qy,qz for the error table");
  sub.add_option("--geometry", o->geometry, "hexapod geometry YAML (with recorded files)")->capture_default_str();
  sub.add_option("--sensor", o->sensor,
                 "six-axis IMU YAML: the noise model of the recorded IMU, or a replacement for the scenario's");
  sub.add_option("--seed", o->seed, "random seed of the simulated sensors (default: the scenario's)");
  sub.add_option("--out", o->out, "folder for estimate.csv (fused pose, strut corrections, TCP error)");
  sub.add_option("--platform-mass", o->platform_mass,
                 "with recorded files: moving mass on the struts [kg], for the strut compliance model");
  sub.add_option("--strut-stiffness", o->strut_stiffness,
                 "with recorded files: axial stiffness of one strut [N/m], for the strut compliance model");
  sub.add_flag(
      "--no-compliance", o->no_compliance,
      "no machine model: no strut flex, sag feed-forward or backlash (as for recorded files without --machine)");
  sub.add_option("--strut-sigma", o->strut_sigma,
                 "1-sigma of an encoder reading against the machine model [m] (default: resolution / sqrt(12) with "
                 "the flex model, 20e-6 without)");
  sub.add_option("--machine", o->machine,
                 "machine file (hexapose commission, docs/formats.md): flex, backlash, IMU calibration and priors "
                 "(default: the nominal model from the drawing)");
  sub.add_option("--json", o->json, "write the error table as JSON, one object per row");
  auto closed = std::make_shared<ClosedLoopRequest>();  // --closed-loop (issue 10): apps/commands/closed_loop.cpp
  addClosedLoopFlags(sub, closed.get());
  return [o, closed] {
    if (!closed->enabled) return runEstimate(*o);
    ClosedLoopRequest q = *closed;
    q.scenario = o->scenario, q.machine = o->machine, q.sensor = o->sensor, q.out = o->out, q.json = o->json;
    q.seed = o->seed;
    return runClosedLoopEstimate(q);
  };
}

const bool registered = registerSubcommand(
    {"estimate",
     "The whole pipeline on a simulated scenario or recorded files: IMU strapdown seeds the FK of the encoder lengths, "
     "EKF fusion, pose error and strut corrections; with a truth, prints the TCP error table [um, urad]",
     setup});

}  // namespace
}  // namespace hexapose::apps
