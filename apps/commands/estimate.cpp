// hexapose estimate: the whole pipeline on a simulated scenario or recorded files, streamed a
// sample at a time (experiments/estimate_run.hpp); estimate.csv is written as the run goes.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_checks.hpp"
#include "closed_loop.hpp"
#include "common.hpp"
#include "hexapose/experiments/estimate_run.hpp"
#include "hexapose/io/csv_stream.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/estimate_csv.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "hexapose/io/machine_yaml.hpp"
#include "hexapose/io/progress.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"
#include "recorded_files.hpp"
#include "subcommand.hpp"

namespace hexapose::apps {
namespace {

struct EstimateOptions : RecordedFiles {
  std::string scenario, truth;
  std::string out, sensor, machine, json;
  long long seed = -1;  ///< -1: not given (the scenario's); the flag refuses a negative one
  /// 0: not given (the flags refuse 0, a negative, NaN or infinity; --process-force-sigma 0 is its default, none)
  double strut_sigma = 0.0, platform_mass = 0.0, strut_stiffness = 0.0, process_force_sigma = 0.0;
  bool no_compliance = false, smooth = false, band_limit_inverse = false;
};

experiments::SimulatedEstimate simulated(const EstimateOptions& o) {
  io::ScenarioConfig config = io::loadScenario(o.scenario);
  if (!config.hexapod) {
    throw io::InputError(o.scenario + ": key 'kind': estimate needs a hexapod scenario (kind: hexapod)");
  }
  if (!o.sensor.empty()) io::replaceSensor(&config, o.sensor);
  const uint64_t seed = o.seed >= 0 ? static_cast<uint64_t>(o.seed) : config.seed;
  experiments::SimulatedEstimate e = experiments::simulateForEstimate(*config.hexapod, seed);
  if (!e.ok) throw std::runtime_error(e.message);
  e.setup.description =
      "scenario " + config.name + " (simulated), IMU " + config.sensor_path + ", seed " + std::to_string(seed);
  return e;
}

int runEstimate(const EstimateOptions& o) {
  const bool from_files = o.scenario.empty();
  if (from_files && (o.imu.empty() || o.encoders.empty() || o.commanded.empty() || o.sensor.empty())) {
    throw io::InputError("without --scenario, estimate needs --imu, --encoders, --commanded and --sensor");
  }
  const bool with_truth = !from_files || !o.truth.empty();
  if (!o.json.empty() && !with_truth) throw io::InputError("--json needs a truth (a simulated scenario or --truth)");
  // The source: the simulation in memory (seconds long), or the files row by row. A recorded
  // record's rate is its first interval (the corrector reports later gaps as time_gap).
  experiments::SimulatedEstimate sim;
  std::optional<io::RecordedExperimentReader> files;
  experiments::EstimateSetup setup;
  if (from_files) {
    const Geometry geometry = io::loadGeometry(o.geometry);
    const imu::ImuModel imu_model = io::loadSixAxisImu(o.sensor);
    files.emplace(geometry, o.imu, o.encoders, o.commanded, o.truth);
    setup = experiments::recordedSetup(geometry, imu_model, files->rateHz(), o.platform_mass, o.strut_stiffness);
    setup.description = "recorded files " + o.imu + ", " + o.encoders + ", IMU " + o.sensor;
  } else {
    sim = simulated(o);
    setup = sim.setup;
  }
  experiments::EstimateChoices choices{{},       o.no_compliance,       o.strut_sigma,
                                       o.smooth, o.process_force_sigma, o.band_limit_inverse};
  if (!o.machine.empty()) choices.machine = io::loadMachine(o.machine);
  const fusion::CorrectorOptions options = experiments::estimateCorrectorOptions(setup, choices);
  std::string why;
  if (!options.isValid(&why)) throw io::InputError((o.machine.empty() ? "estimate options: " : o.machine + ": ") + why);
  if (experiments::encoderResolutionUnknown(choices, options)) {
    std::cerr << "hexapose estimate: note: " << (o.machine.empty() ? std::string("the recorded setup") : o.machine)
              << " states no encoder_resolution, so the strut sigma is " << options.strut_length_sigma
              << " m; add the key (docs/formats.md) or give --strut-sigma\n";
  }

  io::RecordRow row;
  const experiments::EstimateSource source = !files ? experiments::sourceOf(sim) : [&](experiments::EstimateInput* in) {
    if (!files->next(&row)) return false;
    return *in = {row.imu, row.encoders, row.T_b_p_commanded, row.T_b_p_truth}, true;
  };
  std::unique_ptr<io::EstimateCsvWriter> writer, smoothed;  // smoothed.csv: --smooth, same columns
  if (!o.out.empty()) {
    makeOutputDir(o.out);
    writer = std::make_unique<io::EstimateCsvWriter>(o.out + "/estimate.csv", with_truth, setup.geometry.p_p_tcp);
    if (o.smooth) {
      smoothed = std::make_unique<io::EstimateCsvWriter>(o.out + "/smoothed.csv", with_truth, setup.geometry.p_p_tcp);
    }
  }
  const fusion::SmootherOptions smoother;
  io::Progress progress("hexapose estimate", from_files ? 0 : static_cast<int64_t>(sim.imu.size()));
  const auto start = std::chrono::steady_clock::now();
  experiments::EstimateSummary summary;
  try {
    summary = experiments::runEstimate(
        setup.geometry, options, with_truth, setup.rate_hz, source,
        [&](const experiments::EstimateInput& in, const fusion::PipelineSample& s) {
          if (writer) writer->write(s, in.T_b_p_truth);
        },
        [&](int64_t n) { progress.update(n, files ? files->fractionRead() : -1.0); }, 4096,
        o.smooth ? &smoother : nullptr,
        [&](const fusion::PipelineSample& s, const Pose& T_b_p_truth) {
          if (smoothed) smoothed->write(s, T_b_p_truth);
        });
  } catch (const std::exception& e) {
    for (auto* w : {writer.get(), smoothed.get()}) w ? w->stop(e.what()) : void();
    throw;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  progress.finish();
  const std::string machine_source = options.machine.flex.enabled() ? options.machine.source : "none";
  if (!summary.ok) {
    if (writer) writer->stop(summary.message);
    std::fprintf(stderr, "hexapose estimate: %s\n", summary.message.c_str());
    return 1;
  }
  if (writer) writer->finish(summary.summaryLines(machine_source));
  if (smoothed) smoothed->finish({"windowed RTS smoother (fusion/strut_smoother.hpp) over the filter of estimate.csv"});
  if (!summary.message.empty()) std::fprintf(stderr, "hexapose estimate: %s\n", summary.message.c_str());
  std::printf("hexapose estimate: %s; %lld samples at %.0f Hz, geometry %s\n", setup.description.c_str(),
              static_cast<long long>(summary.samples + 1), setup.rate_hz, setup.geometry.name.c_str());
  std::printf("%s\n", experiments::describeMachine(options).c_str());
  if (with_truth) std::printf("%s", fusion::errorTableText(summary.table).c_str());
  std::printf("\ncorrector %s", summary.summaryLines(machine_source)[1].c_str());  // "statuses: ok 2533 ..."
  std::printf(
      "\nlargest strut correction fed back: %.2f um; %.1f us per sample (wall clock, with the encoder-only and "
      "IMU-only references and the streamed reading and writing; the controller's step alone: "
      "tests/benchmarks/corrector_benchmark)\n",
      summary.max_correction * 1e6, seconds / static_cast<double>(summary.samples) * 1e6);
  if (writer) std::printf("wrote %s/estimate.csv%s\n", o.out.c_str(), smoothed ? " and smoothed.csv" : "");
  if (!o.json.empty()) {
    if (!(std::ofstream(o.json) << fusion::errorTableJson(summary.table))) {
      throw io::InputError(o.json + ": cannot open for writing");
    }
    std::printf("wrote %s\n", o.json.c_str());
  }
  return summary.status_counts[static_cast<size_t>(fusion::CorrectorStatus::NonFinite)] > 0 ? 1 : 0;
}
Runner setup(CLI::App& sub) {
  auto o = std::make_shared<EstimateOptions>();
  CLI::Option* scenario =
      sub.add_option("--scenario", o->scenario, "simulate this hexapod scenario YAML (kind: hexapod)");
  addRecordedFileFlags(sub, o.get());
  sub.add_option("--truth", o->truth, "optional reference poses CSV t,x,y,z,qw,qx,qy,qz for the error table");
  sub.add_option("--sensor", o->sensor,
                 "six-axis IMU YAML: the noise model of the recorded IMU, or a replacement for the scenario's");
  // Each number flag refuses what it would otherwise have taken as "not given" (a negative seed,
  // a zero sigma, a NaN mass) or ignored (a seed or a mass where no scenario or no recorded
  // files use it): one line naming the flag, exit 2.
  sub.add_option("--seed", o->seed, "random seed of the simulated sensors (default: the scenario's)")
      ->check(bound(0.0, false, "a seed"))
      ->needs(scenario);
  sub.add_option("--out", o->out, "folder for estimate.csv (fused pose, strut corrections, TCP error)");
  CLI::Option* mass = sub.add_option("--platform-mass", o->platform_mass,
                                     "with recorded files: moving mass on the struts [kg], for the strut compliance "
                                     "model")
                          ->check(finiteBound(0.0, true, "a mass [kg]"))
                          ->excludes(scenario);
  CLI::Option* stiffness =
      sub.add_option("--strut-stiffness", o->strut_stiffness,
                     "with recorded files: axial stiffness of one strut [N/m], for the strut compliance model")
          ->check(finiteBound(0.0, true, "a stiffness [N/m]"))
          ->excludes(scenario);
  mass->needs(stiffness);  // the compliance model takes both; one alone was silently no model
  stiffness->needs(mass);
  sub.add_flag(
      "--no-compliance", o->no_compliance,
      "no machine model: no strut flex, sag feed-forward or backlash (as for recorded files without --machine)");
  sub.add_option("--strut-sigma", o->strut_sigma,
                 "1-sigma of an encoder reading against the machine model [m] (default: resolution / sqrt(12) with "
                 "the flex model, 20e-6 without)")
      ->check(finiteBound(0.0, true, "a length sigma [m]"));
  sub.add_option("--process-force-sigma", o->process_force_sigma,
                 "a process force on the tool you expect (a cut) [N, 1-sigma per axis of b]: its strut flex enters "
                 "the readings' noise (CorrectorOptions::process_force_sigma; default 0: none)")
      ->check(finiteBound(0.0, false, "a force sigma [N]"));
  sub.add_flag("--band-limit-inverse", o->band_limit_inverse,
               "undo the IMU's band limit with a 3-tap FIR designed from the sensor file's filter instead of the "
               "first-order lead (CorrectorOptions::imu_band_limit_inverse)");
  sub.add_option("--machine", o->machine,
                 "machine file (hexapose commission, docs/formats.md): flex, backlash, IMU calibration and priors "
                 "(default: the nominal model from the drawing)");
  sub.add_option("--json", o->json, "write the error table as JSON, one object per row");
  sub.add_flag("--smooth", o->smooth,
               "also the windowed RTS smoother over the filter: OUT/smoothed.csv and a fused_smoothed row");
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
