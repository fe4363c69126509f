// hexapose commission (issue 9): identify the machine model from one excitation record,
// simulated (--scenario) or recorded (--imu --encoders --commanded --geometry --sensor
// --prior), write DIR/machine.yaml (and DIR/prior.yaml, the start), print nominal /
// identified +- sigma / truth, and optionally a JSON list of every scalar parameter.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

#include "common.hpp"
#include "hexapose/commission/simulated.hpp"
#include "hexapose/imu/gravity.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "hexapose/io/machine_yaml.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"
#include "subcommand.hpp"

namespace hexapose::apps {
namespace {

namespace fs = std::filesystem;

struct CommissionOptions {
  std::string scenario;
  std::optional<long long> seed;
  std::string imu, encoders, commanded, sensor, prior;
  std::string geometry = configPath("hexapods/machine-tool.yaml");
  std::string out;
  std::string json;
  double knot_spacing = 0.0;
  int imu_decimation = 0;
  int max_iterations = 0;
  double max_encoder_gap = 2e-3;
  bool verbose = false;
  bool exact_imu = false;
  bool band_limit_model = false;
};

struct Setup {
  std::string description;
  commission::CommissioningRecord record;
  fusion::MachineModel prior;
  commission::IdentifyOptions options;
  std::optional<fusion::MachineModel> truth;
  // Which file a record problem is reported against.
  std::string imu_file, encoders_file, commanded_file, geometry_file;
};

Setup simulated(const CommissionOptions& o) {
  const io::ScenarioConfig config = io::loadScenario(o.scenario);
  if (!config.hexapod) throw io::InputError(o.scenario + ": key 'kind': commission needs a hexapod scenario");
  if (o.seed && *o.seed < 0) throw io::InputError("--seed: expected a seed >= 0");
  const sim::HexapodScenario& s = *config.hexapod;
  const uint64_t seed = o.seed ? static_cast<uint64_t>(*o.seed) : config.seed;
  const sim::HexapodRunResult run = sim::runHexapod(s, seed, 0);
  if (!run.summary.ok()) throw std::runtime_error(o.scenario + ": the simulation failed: " + run.summary.message);
  Setup u;
  u.record = commission::recordFromRun(run, s.geometry);
  const sim::HexapodNominal nominal = s.nominal();
  u.prior = commission::priorFromNominal(nominal, s.imu);
  u.options = commission::optionsFor(s.imu, s.sample_rate_hz, nominal.encoder_resolution);
  u.truth = commission::trueMachineModel(s, run.time_since_power_on);
  if (o.exact_imu) {
    // Diagnostic: the sensor's error-free input (true mount and time offset, no sensor
    // errors), to separate the sensor model from the machine model.
    u.record.imu = run.imu_exact;
    sim::HexapodScenario ideal = s;
    ideal.imu = imu::ImuModel{};
    u.truth = commission::trueMachineModel(ideal, run.time_since_power_on);
    u.options.filter_delay = 0.0;
    u.options.imu_filter.clear();
    u.options.accel_sigma.setConstant(1e-3);
    u.options.gyro_sigma.setConstant(1e-5);
  }
  u.description = "scenario " + config.name + " (simulated, " + o.scenario + "), seed " + std::to_string(seed);
  u.imu_file = u.encoders_file = u.commanded_file = u.geometry_file = o.scenario;
  return u;
}

Setup recorded(const CommissionOptions& o) {
  if (o.imu.empty() || o.encoders.empty() || o.commanded.empty() || o.sensor.empty() || o.prior.empty()) {
    throw io::InputError(
        "without --scenario, commission needs --imu, --encoders, --commanded, --sensor and --prior (a machine file "
        "with the nominal values and their 1-sigma)");
  }
  Setup u;
  u.record.geometry = io::loadGeometry(o.geometry);
  const io::SensorConfig sensor = io::loadSensor(o.sensor);
  if (!sensor.six_axis) throw io::InputError(o.sensor + ": key 'kind': --sensor needs a six-axis-imu");
  u.prior = io::loadMachine(o.prior);
  TimedImu imu = readImuCsv(o.imu);
  const TimedLengths encoders = readLengthsCsv(o.encoders);
  const TimedLengths commanded = readLengthsCsv(o.commanded);
  std::vector<double> t;
  for (const auto& s : imu.samples) t.push_back(s.t);
  requireSameTimes(t, o.imu, encoders.t, encoders.lines, o.encoders);
  requireSameTimes(t, o.imu, commanded.t, commanded.lines, o.commanded);
  if (t.size() < 3) throw io::InputError(o.imu + ": need at least 3 samples");
  const Geometry& g = u.record.geometry;
  u.record.g_b = imu::gravityInBase(g.site.latitude_rad, g.site.height_m, g.R_level_b, g.site.gravity);
  u.record.t = t;
  u.record.imu = std::move(imu.samples);
  u.record.encoders = encoders.lengths;
  u.record.commanded = commanded.lengths;
  const double rate = static_cast<double>(t.size() - 1) / (t.back() - t.front());
  u.options = commission::optionsFor(sensor.imu, rate, 1e-6);
  u.options.encoder_sigma = 1e-6 / std::sqrt(12.0);
  u.description = "recorded files " + o.imu + ", " + o.encoders + ", " + o.commanded + ", IMU " + o.sensor;
  u.imu_file = o.imu;
  u.encoders_file = o.encoders;
  u.commanded_file = o.commanded;
  u.geometry_file = o.geometry;
  return u;
}

/// The file a checkRecord message is about (its first word names the series).
std::string culprit(const Setup& u, const std::string& why) {
  if (why.rfind("the IMU", 0) == 0 || why.rfind("IMU", 0) == 0) return u.imu_file;
  if (why.rfind("the encoder", 0) == 0 || why.rfind("encoder clock", 0) == 0) return u.encoders_file;
  if (why.find("outside the geometry's stroke") != std::string::npos) return u.geometry_file + " / " + u.commanded_file;
  if (why.rfind("encoder", 0) == 0) return u.encoders_file + " / " + u.geometry_file;
  if (why.rfind("commanded", 0) == 0 || why.rfind("the commanded", 0) == 0) return u.commanded_file;
  return u.encoders_file;
}

/// Display scale and unit for a parameter (SI in files and JSON; readable in the table).
void displayUnit(const std::string& name, const std::string& unit, double* scale, std::string* shown) {
  *scale = 1.0;
  *shown = unit;
  if (name.rfind("backlash", 0) == 0) *scale = 1e6, *shown = "um";
  if (name.rfind("mass_over_stiffness", 0) == 0) *scale = 1e6, *shown = "us^2";
  if (name.rfind("strut_damping", 0) == 0 || name == "time_offset") *scale = 1e6, *shown = "us";
  if (name.rfind("center_of_mass", 0) == 0 || name.rfind("imu_lever_arm", 0) == 0) *scale = 1e3, *shown = "mm";
  if (name.rfind("imu_mount_rotation", 0) == 0) *scale = 1e3, *shown = "mrad";
  if (name.rfind("accel_bias", 0) == 0) *scale = 1e6 / 9.80665, *shown = "ug";
  if (name.rfind("gyro_bias", 0) == 0) *scale = 180.0 / M_PI * 3600.0, *shown = "deg/h";
  if (unit == "1") *scale = 1e6, *shown = "ppm";
}

std::string jsonNumber(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

int runCommission(const CommissionOptions& o) {
  if (o.out.empty()) throw io::InputError("--out: the output folder is required");
  Setup u = o.scenario.empty() ? recorded(o) : simulated(o);
  if (!o.band_limit_model) u.options.imu_filter.clear();
  if (o.knot_spacing > 0.0) u.options.knot_spacing = o.knot_spacing;
  if (o.imu_decimation > 0) u.options.imu_decimation = o.imu_decimation;
  if (o.max_iterations > 0) u.options.max_iterations = o.max_iterations;
  u.options.progress = o.verbose;
  std::string why;
  if (!u.options.isValid(&why)) throw io::InputError("options: " + why);
  if (!commission::checkRecord(u.record, o.max_encoder_gap, &why)) throw io::InputError(culprit(u, why) + ": " + why);
  if (!u.prior.isValid(&why)) throw io::InputError(o.prior + ": " + why);

  const fs::path dir(o.out);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw io::InputError(o.out + ": cannot create the output folder: " + ec.message());

  const auto start = std::chrono::steady_clock::now();
  const commission::IdentifyResult r = commission::identifyMachine(u.record, u.prior, u.options);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (o.verbose) std::printf("%s\n", r.solver_report.c_str());
  const double duration = u.record.t.back() - u.record.t.front();
  std::printf("hexapose commission: %s; %zu samples (%.1f s), knots every %.1f ms, IMU every %d samples\n",
              u.description.c_str(), u.record.t.size(), duration, u.options.knot_spacing * 1e3,
              u.options.imu_decimation);
  std::printf("status %s, %d iterations, cost %.4g -> %.4g; %.2f s wall (%.2f s solve, %.2f s covariance)\n",
              commission::toString(r.status), r.iterations, r.initial_cost, r.final_cost, wall, r.solve_seconds,
              r.covariance_seconds);
  if (!r.usable()) {
    std::fprintf(stderr, "hexapose commission: the identification failed: %s\n", r.message.c_str());
    return 1;
  }
  std::printf("residual RMS: encoders %.3f um; accel [%.4f %.4f %.4f] m/s^2; gyro [%.2e %.2e %.2e] rad/s\n\n",
              r.encoder_rms * 1e6, r.accel_rms.x(), r.accel_rms.y(), r.accel_rms.z(), r.gyro_rms.x(), r.gyro_rms.y(),
              r.gyro_rms.z());

  std::vector<commission::ParameterReport> truth;
  if (u.truth) truth = commission::flattenModel(*u.truth);
  std::printf("| %-26s | %-6s | %12s | %12s | %10s |%s\n", "parameter", "unit", "nominal", "identified", "1-sigma",
              u.truth ? "        truth | err/sigma |" : "");
  std::printf("|----------------------------|--------|--------------|--------------|------------|%s\n",
              u.truth ? "--------------|-----------|" : "");
  for (size_t i = 0; i < r.parameters.size(); ++i) {
    const auto& p = r.parameters[i];
    double scale;
    std::string unit;
    displayUnit(p.name, p.unit, &scale, &unit);
    std::printf("| %-26s | %-6s | %12.4f | %12.4f | %10.4f |", p.name.c_str(), unit.c_str(), p.nominal * scale,
                p.estimate * scale, p.sigma * scale);
    if (u.truth) {
      const double t = truth[i].estimate;
      std::printf(" %12.4f | %9.2f |", t * scale, p.sigma > 0.0 ? (p.estimate - t) / p.sigma : 0.0);
    }
    std::printf("%s\n", p.observable ? "" : " unobservable (kept at the prior)");
  }

  fusion::MachineModel out = r.model;
  const std::string machine_path = (dir / "machine.yaml").string();
  io::saveMachine(machine_path, out,
                  "hexapose commission: " + u.description + "\nstatus " + commission::toString(r.status) +
                      "; unobservable parameters are kept at their prior value and sigma");
  io::saveMachine((dir / "prior.yaml").string(), u.prior,
                  "hexapose commission: the prior (nominal machine) of the fit");
  std::printf("\nwrote %s (and prior.yaml)\n", machine_path.c_str());

  if (!o.json.empty()) {
    std::ofstream js(o.json);
    js << "[\n";
    for (size_t i = 0; i < r.parameters.size(); ++i) {
      const auto& p = r.parameters[i];
      js << "  {\"name\": \"" << p.name << "\", \"unit\": \"" << p.unit << "\", \"nominal\": " << jsonNumber(p.nominal)
         << ", \"estimate\": " << jsonNumber(p.estimate) << ", \"sigma\": " << jsonNumber(p.sigma)
         << ", \"observable\": " << (p.observable ? "true" : "false");
      if (u.truth) js << ", \"truth\": " << jsonNumber(truth[i].estimate);
      js << "}" << (i + 1 < r.parameters.size() ? "," : "") << "\n";
    }
    js << "]\n";
    js.close();
    if (!js) throw io::InputError(o.json + ": cannot write the JSON file");
  }
  return r.status == commission::IdentifyStatus::Converged ? 0 : 1;
}

Runner setup(CLI::App& sub) {
  auto o = std::make_shared<CommissionOptions>();
  sub.add_option("--scenario", o->scenario, "hexapod scenario to simulate, e.g. config/scenarios/commissioning.yaml");
  sub.add_option("--seed", o->seed, "random seed of the simulation (default: the scenario's)");
  sub.add_option("--imu", o->imu, "recorded six-axis IMU CSV t,ax,ay,az,wx,wy,wz [s, m/s^2, rad/s]");
  sub.add_option("--encoders", o->encoders, "recorded encoder lengths CSV t,l1..l6 [s, m] (sag removed)");
  sub.add_option("--commanded", o->commanded, "commanded lengths CSV t,l1..l6 [s, m]");
  sub.add_option("--geometry", o->geometry, "hexapod geometry YAML (recorded mode)");
  sub.add_option("--sensor", o->sensor, "IMU sensor file (recorded mode): noise, band limit");
  sub.add_option("--prior", o->prior, "machine file with the nominal values and 1-sigma priors (recorded mode)");
  sub.add_option("--out", o->out, "output folder: DIR/machine.yaml, DIR/prior.yaml")->required();
  sub.add_option("--json", o->json,
                 "write every scalar parameter as JSON {name, unit, nominal, estimate, sigma, truth}");
  sub.add_option("--knot-spacing", o->knot_spacing, "deviation spline knot spacing [s] (default 0.002)");
  sub.add_option("--imu-decimation", o->imu_decimation, "use every n-th IMU sample (default 2)");
  sub.add_option("--max-iterations", o->max_iterations, "solver iterations per pass (default 20)");
  sub.add_option("--max-encoder-gap", o->max_encoder_gap,
                 "largest |encoder - commanded| [m] a record of this geometry may show (default 0.002)");
  sub.add_flag("--verbose", o->verbose, "print Ceres' full report");
  sub.add_flag("--band-limit-model", o->band_limit_model,
               "filter the predicted IMU samples by the sensor file's band limit (default: a pure group delay)");
  sub.add_flag("--exact-imu", o->exact_imu,
               "simulated only, diagnostic: identify from the IMU's error-free input (true mount and time offset)");
  return [o] { return runCommission(*o); };
}

const bool registered = registerSubcommand(
    {"commission", "Identify the machine model (compliance, backlash, IMU calibration) from an excitation record",
     setup});

}  // namespace
}  // namespace hexapose::apps
