// hexapose commission (issue 9): identify the machine model from one excitation record, simulated
// (--scenario, --sensor for another IMU; also DIR/truth.yaml) or recorded (--imu --encoders
// --commanded --geometry --sensor --prior); write DIR/machine.yaml and DIR/prior.yaml, print nominal /
// identified +- sigma / truth, optionally JSON. --chunk-seconds: chunk by chunk (commission/chunks.hpp).
// --bootstrap N (simulated only): the parametric-bootstrap bias correction (commission/bootstrap.hpp).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "cli_checks.hpp"
#include "cli_lists.hpp"
#include "common.hpp"
#include "hexapose/commission/bootstrap.hpp"
#include "hexapose/commission/chunks.hpp"
#include "hexapose/commission/simulated.hpp"
#include "hexapose/io/csv_stream.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "hexapose/io/machine_yaml.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"
#include "recorded_files.hpp"
#include "subcommand.hpp"

namespace hexapose::apps {
namespace {

struct CommissionOptions : RecordedFiles {
  std::string scenario;
  std::optional<long long> seed;
  std::string sensor, prior;
  std::string out, json;
  double knot_spacing = 0.0, chunk_seconds = 0.0, max_encoder_gap = 2e-3;  ///< 0: the defaults (not given)
  int imu_decimation = 0, max_iterations = 0, chunk_every = 1;             ///< 0: the defaults (not given)
  bool verbose = false, exact_imu = false, band_limit_model = false;
  std::string band_limit = "filtered";
  std::string solver = "banded";
  std::string angular_acceleration = "auto";
  std::string encoder_runs = "each";
  std::string quantisation = "position";
  std::string bootstrap;             ///< replicas of the bootstrap correction (empty: none), parsed by countFlag
  std::string bootstrap_iterations;  ///< how often the bias is estimated (empty: once)
  std::vector<std::string> bootstrap_groups;  ///< the parameter groups to correct (empty: all)
};

/// A count flag: an integer >= `least` written as digits, or `absent` when not given.
int countFlag(const std::string& flag, const std::string& text, int least, int absent, const char* what) {
  if (text.empty()) return absent;
  const std::string expected =
      flag + ": expected an integer number of " + what + " >= " + std::to_string(least) + ", got '" + text + "'";
  if (text.size() > 6 || text.find_first_not_of("0123456789") != std::string::npos) throw io::InputError(expected);
  const int n = std::stoi(text);
  if (n < least) throw io::InputError(expected);
  return n;
}

commission::CommissioningSetup simulated(const CommissionOptions& o, std::optional<sim::HexapodScenario>* scenario,
                                         uint64_t* seed) {
  io::ScenarioConfig config = io::loadScenario(o.scenario);
  if (!config.hexapod) throw io::InputError(o.scenario + ": key 'kind': commission needs a hexapod scenario");
  if (!o.sensor.empty()) io::replaceSensor(&config, o.sensor);  // the simulated IMU and the prior's
  if (o.seed && *o.seed < 0) throw io::InputError("--seed: expected a seed >= 0");
  commission::CommissioningSetup u;
  std::string why;
  *seed = o.seed ? static_cast<uint64_t>(*o.seed) : config.seed;
  if (!commission::simulateCommissioning(*config.hexapod, *seed, o.exact_imu, &u, &why))
    throw std::runtime_error(o.scenario + ": " + why);
  *scenario = *config.hexapod;
  u.record.sources = {o.scenario, o.scenario, o.scenario, o.scenario};
  u.description += " from " + o.scenario + ", IMU " + config.sensor_path;
  return u;
}

commission::CommissioningSetup recorded(const CommissionOptions& o) {
  if (o.imu.empty() || o.encoders.empty() || o.commanded.empty() || o.sensor.empty() || o.prior.empty()) {
    throw io::InputError(
        "without --scenario, commission needs --imu, --encoders, --commanded, --sensor and --prior (a machine file "
        "with the nominal values and their 1-sigma)");
  }
  const imu::ImuModel sensor = io::loadSixAxisImu(o.sensor);
  commission::CommissioningSetup u;
  u.description = "recorded files " + o.imu + ", " + o.encoders + ", " + o.commanded + ", IMU " + o.sensor;
  commission::CommissioningRecord& r = u.record;
  r = commission::recordFromSeries(io::loadGeometry(o.geometry), {}, {}, {},
                                   {o.imu, o.encoders, o.commanded, o.geometry});
  u.prior = io::loadMachine(o.prior);
  // With --chunk-seconds only two rows (the rate); streamedChunks reads the files a chunk at a time.
  io::JoinedRecordReader files(o.imu, o.encoders, o.commanded);
  for (io::RecordRow row; (o.chunk_seconds == 0.0 || r.t.size() < 2) && files.next(&row);) {
    r.t.push_back(row.imu.t);
    r.imu.push_back(row.imu);
    r.encoders.push_back(row.encoders);
    r.commanded.push_back(row.commanded);
  }
  u.rate_hz = files.firstInterval() > 0.0 ? 1.0 / files.firstInterval() : 1.0;
  // The encoders' resolution is the prior file's data-sheet value; an older prior without it
  // keeps the former 1 um and says so.
  if (!(u.prior.encoder_resolution > 0.0)) {
    std::cerr << "hexapose commission: note: " << o.prior
              << " states no encoder_resolution; the encoder sigma assumes 1e-06 m (docs/formats.md)\n";
  }
  u.options =
      commission::optionsFor(sensor, u.rate_hz, u.prior.encoder_resolution > 0.0 ? u.prior.encoder_resolution : 1e-6);
  // Without a known resolution the sigmas are the white ones (IdentifyResult::sigma_note says so).
  u.options.encoder_resolution = u.prior.encoder_resolution;
  return u;
}

/// The recorded files a chunk at a time (issue 15: memory of one chunk, not of the record).
commission::ChunkSource streamedChunks(const CommissionOptions& o, const commission::CommissioningSetup& u) {
  auto files = std::make_shared<io::JoinedRecordReader>(o.imu, o.encoders, o.commanded);
  auto chunks = std::make_shared<commission::ChunkBuilder>(u.record.geometry, u.record.g_b, u.record.sources,
                                                           std::lround(o.chunk_seconds * u.rate_hz));
  return [files, chunks](commission::CommissioningRecord* chunk, std::string*) {
    io::RecordRow row;
    while (!chunks->hasChunk() && files->next(&row)) chunks->push(row.imu, row.encoders, row.commanded);
    return chunks->take(chunk);
  };
}

/// One problem over the whole record allocates and frees Ceres' Jacobian and normal-equation
/// buffers (hundreds of MB) at every solve and covariance slice; glibc serves each from a fresh
/// mmap, so every use first page-faults and zeroes it. Keeping freed memory in the heap (no
/// mmap, no trim) made the 60 s commissioning take 53 s of CPU instead of 75 s (seed 4001,
/// load ~7; the same estimates to the bit; peak RSS 1.31 GB against 1.20 GB). Not for the
/// chunked runs, whose memory bound is their point.
void keepFreedMemory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
#endif
}

int runCommission(const CommissionOptions& o) {
  if (o.out.empty()) throw io::InputError("--out: the output folder is required");
  const int replicas = countFlag("--bootstrap", o.bootstrap, 2, 0, "replicas");
  const int iterations = countFlag("--bootstrap-iterations", o.bootstrap_iterations, 1, 1, "iterations");
  if (replicas == 0 && !o.bootstrap_iterations.empty())
    throw io::InputError("--bootstrap-iterations: needs --bootstrap N");
  if (replicas == 0 && !o.bootstrap_groups.empty()) throw io::InputError("--bootstrap-parameters: needs --bootstrap N");
  commission::BootstrapOptions boot_options;
  boot_options.replicas = replicas;
  boot_options.iterations = iterations;
  boot_options.groups = o.bootstrap_groups;
  // countFlag has checked the counts: what isValid can still refuse is a group name
  if (std::string why; replicas > 0 && !boot_options.isValid(&why))
    throw io::InputError("--bootstrap-parameters: " + why);
  if (replicas > 0 && o.scenario.empty())
    throw io::InputError("--bootstrap: needs --scenario (it simulates the identified machine)");
  if (replicas > 0 && (o.exact_imu || o.chunk_seconds > 0.0))
    throw io::InputError("--bootstrap: not with --exact-imu or --chunk-seconds");
  if (!(o.chunk_seconds > 0.0)) keepFreedMemory();
  const auto record_start = std::chrono::steady_clock::now();
  std::optional<sim::HexapodScenario> scenario;
  uint64_t seed = 0;
  commission::CommissioningSetup u = o.scenario.empty() ? recorded(o) : simulated(o, &scenario, &seed);
  const double record_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - record_start).count();
  u.options.band_limit = o.band_limit_model ? commission::BandLimitModel::Filtered
                                            : parseFlag<commission::BandLimitModel>("--band-limit", o.band_limit);
  if (o.knot_spacing > 0.0) u.options.knot_spacing = o.knot_spacing;
  if (o.imu_decimation > 0) u.options.imu_decimation = o.imu_decimation;
  if (o.max_iterations > 0) u.options.max_iterations = o.max_iterations;
  if (o.encoder_runs != "one" && o.encoder_runs != "each")
    throw io::InputError("--encoder-runs: expected one or each, got '" + o.encoder_runs + "'");
  u.options.weigh_encoder_runs = o.encoder_runs == "one";
  if (o.angular_acceleration == "on" || o.angular_acceleration == "off") {
    u.options.load_angular_acceleration = o.angular_acceleration == "on";
  } else if (o.angular_acceleration != "auto") {
    throw io::InputError("--angular-acceleration: expected auto, on or off, got '" + o.angular_acceleration + "'");
  }
  u.options.progress = o.verbose;
  u.options.solver = parseFlag<commission::IdentifySolver>("--solver", o.solver);
  u.options.quantisation_correlation =
      parseFlag<commission::QuantisationCorrelation>("--quantisation-correlation", o.quantisation);
  std::string why;
  if (!u.options.isValid(&why)) throw io::InputError("options: " + why);
  const bool chunked = o.chunk_seconds > 0.0;
  if (!chunked && !commission::checkRecord(u.record, o.max_encoder_gap, &why)) throw io::InputError(why);
  if (!u.prior.isValid(&why)) throw io::InputError(o.prior + ": " + why);
  const std::filesystem::path dir = makeOutputDir(o.out);

  const std::clock_t cpu_start = std::clock();
  const commission::IdentifyResult r =
      !chunked ? commission::identifyMachine(u.record, u.prior, u.options)
               : commission::identifyInChunks(
                     o.scenario.empty() ? streamedChunks(o, u) : commission::chunksOf(u.record, o.chunk_seconds),
                     u.prior, u.options, o.max_encoder_gap, o.chunk_every);
  const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  if (o.verbose) std::printf("%s\n", r.solver_report.c_str());
  std::printf(
      "hexapose commission: %s; %zu samples (%.1f s) in %d chunk(s), knots every %.1f ms, IMU every %d "
      "samples\nstatus %s, %d iterations, cost %.4g -> %.4g; identification %.2f s wall (%.2f s solve, %.2f s "
      "covariance), %.2f s CPU (all threads); the record took %.2f s to %s (not counted)\n",
      u.description.c_str(), r.samples, static_cast<double>(r.samples) / u.rate_hz, r.chunks,
      u.options.knot_spacing * 1e3, u.options.imu_decimation, commission::toString(r.status), r.iterations,
      r.initial_cost, r.final_cost, r.solve_seconds + r.covariance_seconds, r.solve_seconds, r.covariance_seconds,
      cpu_seconds, record_seconds, o.scenario.empty() ? "read" : "simulate");
  if (r.chunks_skipped > 0) std::printf("%s\n", commission::describeDecimation(r, u.rate_hz, o.chunk_every).c_str());
  if (!r.usable()) {
    std::fprintf(stderr, "hexapose commission: the identification failed: %s\n", r.message.c_str());
    return 1;
  }
  std::printf("residual RMS: encoders %.3f um; accel [%.4f %.4f %.4f] m/s^2; gyro [%.2e %.2e %.2e] rad/s\n",
              r.encoder_rms * 1e6, r.accel_rms.x(), r.accel_rms.y(), r.accel_rms.z(), r.gyro_rms.x(), r.gyro_rms.y(),
              r.gyro_rms.z());
  if (!r.sigma_note.empty()) std::printf("%s\n", r.sigma_note.c_str());
  if (!r.sigma_with_quantisation && !r.sigma_note.empty()) std::cerr << "hexapose commission: " << r.sigma_note << "\n";
  std::printf("\n");

  // The bootstrap: the correction of the fit's bias from N replicas of the identified machine.
  std::optional<commission::BootstrapResult> boot;
  if (replicas > 0) {
    boot_options.seed = seed;
    boot = commission::bootstrapCorrection(*scenario, r, u.prior, u.options, boot_options);
    if (boot->status != commission::BootstrapStatus::Corrected) {
      std::fprintf(stderr, "hexapose commission: the bootstrap failed (%s): %s\n", commission::toString(boot->status),
                   boot->message.c_str());
      return 1;
    }
    std::string seeds;
    for (uint64_t s : boot->seeds) seeds += (seeds.empty() ? "" : ", ") + std::to_string(s);
    std::printf(
        "bootstrap: %d replicas of the identified machine (seeds %s), %d iteration(s), in %.1f s wall; %zu parameters "
        "corrected%s\n"
        "(the table: identified = fit - bias, 1-sigma = sqrt(sigma_fit^2 + spread^2 / N); the fit's own in "
        "machine-fit.yaml)\n\n",
        boot->replicas, seeds.c_str(), boot->iterations, boot->seconds, boot->corrected.size(),
        boot->time_offset_clamped ? "; the plant's time offset clamped to [0, 1 / rate]" : "");
  }
  const std::vector<commission::ParameterReport>& parameters = boot ? boot->parameters : r.parameters;
  const fusion::MachineModel& model = boot ? boot->model : r.model;

  std::vector<commission::ParameterReport> truth;
  if (u.truth) truth = commission::flattenModel(*u.truth);
  std::printf("| %-26s | %-6s | %12s | %12s | %10s |%s\n", "parameter", "unit", "nominal", "identified", "1-sigma",
              u.truth ? "        truth | err/sigma |" : "");
  std::printf("|----------------------------|--------|--------------|--------------|------------|%s\n",
              u.truth ? "--------------|-----------|" : "");
  for (size_t i = 0; i < parameters.size(); ++i) {
    const auto& p = parameters[i];
    const auto [scale, unit] = commission::displayUnit(p.name, p.unit);
    std::printf("| %-26s | %-6s | %12.4f | %12.4f | %10.4f |", p.name.c_str(), unit.c_str(), p.nominal * scale,
                p.estimate * scale, p.sigma * scale);
    if (u.truth) {
      const double t = truth[i].estimate;
      std::printf(" %12.4f | %9.2f |", t * scale, p.sigma > 0.0 ? (p.estimate - t) / p.sigma : 0.0);
    }
    if (p.bootstrap && p.bootstrap->corrected) {
      const auto& b = *p.bootstrap;
      std::printf(" fit %.4f, bias %.4f, spread %.4f (%.2f fit sigma)", b.fit_estimate * scale, b.bias * scale,
                  b.spread * scale, b.fit_sigma > 0.0 ? b.spread / b.fit_sigma : 0.0);
    }
    std::printf("%s\n", p.observable ? "" : " unobservable (kept at the prior)");
  }

  const std::string machine_path = (dir / "machine.yaml").string();
  const std::string header = "hexapose commission: " + u.description + "\nstatus " + commission::toString(r.status) +
                             "; unobservable parameters are kept at their prior value and sigma";
  if (!boot) {
    io::saveMachine(machine_path, r.model, header);
  } else {
    std::string seeds, names;
    for (uint64_t s : boot->seeds) seeds += (seeds.empty() ? "" : " ") + std::to_string(s);
    for (const std::string& n : boot->corrected) names += (names.empty() ? "" : " ") + n;
    io::saveMachine(
        machine_path, model,
        header + "\nbias_correction: parametric_bootstrap\nbias_correction_replicas: " +
            std::to_string(boot->replicas) + "\nbias_correction_iterations: " + std::to_string(boot->iterations) +
            "\nbias_correction_seeds: " + seeds + "\nbias_correction_sigma: sqrt(sigma_fit^2 + spread^2 / replicas)" +
            "\nbias_correction_parameters: " + names);
    io::saveMachine((dir / "machine-fit.yaml").string(), r.model,
                    header + "\nthe fit before the bootstrap's bias correction (machine.yaml)");
  }
  io::saveMachine((dir / "prior.yaml").string(), u.prior,
                  "hexapose commission: the prior (nominal machine) of the fit");
  if (u.truth)  // a reference to score an estimator against, never a result
    io::saveMachine((dir / "truth.yaml").string(), commission::truthReference(*u.truth, model),
                    "hexapose commission: the SIMULATOR's truth with the fit's sigmas (commission::truthReference)");
  std::printf("\nwrote %s (and prior.yaml%s%s)\n", machine_path.c_str(), u.truth ? ", truth.yaml" : "",
              boot ? ", machine-fit.yaml" : "");

  if (!o.json.empty() && !(std::ofstream(o.json) << commission::parametersJson(parameters, u.truth ? &truth : nullptr)))
    throw io::InputError(o.json + ": cannot write the JSON file");
  return r.status == commission::IdentifyStatus::Converged ? 0 : 1;
}

Runner setup(CLI::App& sub) {
  auto o = std::make_shared<CommissionOptions>();
  sub.add_option("--scenario", o->scenario, "hexapod scenario to simulate, e.g. config/scenarios/commissioning.yaml");
  sub.add_option("--seed", o->seed, "random seed of the simulation (default: the scenario's)");
  addRecordedFileFlags(sub, o.get());
  sub.add_option("--sensor", o->sensor,
                 "six-axis IMU YAML: the recorded IMU's (noise, band limit, the prior's bias and scale sigmas), or a "
                 "replacement for the scenario's (the simulated IMU and the prior)");
  sub.add_option("--prior", o->prior, "machine file with the nominal values and 1-sigma priors (recorded mode)");
  sub.add_option("--out", o->out, "output folder: DIR/machine.yaml, DIR/prior.yaml (simulated: DIR/truth.yaml)")
      ->required();
  sub.add_option("--json", o->json,
                 "write every scalar parameter as JSON {name, unit, nominal, estimate, sigma, truth}");
  sub.add_option("--knot-spacing", o->knot_spacing, "deviation spline knot spacing [s] (default 0.002)")
      ->check(bound(0.0, true, "a spacing [s]"));
  sub.add_option("--imu-decimation", o->imu_decimation, "use every n-th IMU sample (default 2)")
      ->check(bound(1.0, false, "an integer"));
  sub.add_option("--max-iterations", o->max_iterations, "solver iterations per pass (default 20)")
      ->check(bound(1.0, false, "an integer"));
  CLI::Option* chunk =
      sub.add_option("--chunk-seconds", o->chunk_seconds,
                     "identify chunk by chunk, each at least S s cut at a rest (long records; default: one problem)")
          ->check(bound(0.0, true, "a duration [s]"));
  sub.add_option("--chunk-every", o->chunk_every,
                 "with --chunk-seconds, a documented decimation: solve only every K-th chunk (1st, K+1-th, ...)")
      ->check(bound(1.0, false, "an integer"))
      ->needs(chunk);
  sub.add_option("--max-encoder-gap", o->max_encoder_gap,
                 "largest |encoder - commanded| [m] a record of this geometry may show (default 0.002)")
      ->check(bound(0.0, false, "a length [m]"));
  sub.add_flag("--verbose", o->verbose, "print the solver's iterations and report");
  sub.add_option("--band-limit", o->band_limit,
                 "how the fit takes the sensor file's band limit: filtered (default: the predicted IMU samples "
                 "through its impulse response) or group_delay (the motion at its DC group delay: faster, but the "
                 "delay grows with frequency and biased the time offset by +30 us on the MEMS commissioning)")
      ->capture_default_str();
  sub.add_option("--solver", o->solver,
                 "the least-squares solver: banded (default: the spline's block band and the machine parameters' "
                 "Schur complement) or ceres (Ceres' sparse Cholesky, for comparisons)")
      ->capture_default_str();
  sub.add_option("--angular-acceleration", o->angular_acceleration,
                 "whether the flex load takes the deviation's angular acceleration: auto (default: when the gyro's "
                 "noise allows, IdentifyOptions::load_angular_acceleration; on with --exact-imu), on or off")
      ->capture_default_str();
  sub.add_option("--encoder-runs", o->encoder_runs,
                 "how N identical readings of a strut (a rest, rests at one pose, the play's crossing) weigh: each "
                 "(default: every reading independent) or one (as one reading: their quantisation error is one)")
      ->capture_default_str();
  sub.add_option("--quantisation-correlation", o->quantisation,
                 "the sigmas' model of the encoders' quantisation error, with a known encoder resolution the sandwich "
                 "with its correlation: position (default: decorrelates with the distance between positions, every "
                 "visit of a position shares its error) or travel (decorrelates as the strut travels one count "
                 "between samples; a rest is one error); or white (every reading independent, (J^T J)^-1)")
      ->capture_default_str();
  sub.add_flag("--band-limit-model", o->band_limit_model, "the same as --band-limit filtered (the default)");
  sub.add_option("--bootstrap", o->bootstrap,
                 "simulated only: correct the fit's bias by a parametric bootstrap of N >= 2 replicas (the identified "
                 "machine simulated with N new seeds and identified again; about N more fits); machine-fit.yaml "
                 "keeps the uncorrected fit");
  sub.add_option("--bootstrap-parameters", o->bootstrap_groups,
                 "with --bootstrap: correct only these parameter groups (comma-separated JSON names before [k], "
                 "e.g. center_of_mass,imu_lever_arm; default: every observable parameter)")
      ->delimiter(',');
  sub.add_option("--bootstrap-iterations", o->bootstrap_iterations,
                 "with --bootstrap: estimate the bias K >= 1 times, first at the fit, then at the last corrected "
                 "model (the same seeds; K N fits; default 1)");
  sub.add_flag("--exact-imu", o->exact_imu,
               "simulated only, diagnostic: identify from the IMU's error-free input (true mount and time offset)");
  return [o] { return runCommission(*o); };
}

const bool registered = registerSubcommand(
    {"commission", "Identify the machine model (compliance, backlash, IMU calibration) from an excitation record",
     setup});

}  // namespace
}  // namespace hexapose::apps
