#include "hexapose/experiments/estimate_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace hexapose::experiments {

SimulatedEstimate simulateForEstimate(const sim::HexapodScenario& scenario, uint64_t seed) {
  SimulatedEstimate e;
  sim::HexapodRunResult run = sim::runHexapod(scenario, seed, 0);
  if (!run.summary.ok()) {
    e.message = "simulation failed: " + run.summary.message;
    return e;
  }
  e.ok = true;
  e.setup = simulatedSetup(scenario);
  e.imu = std::move(run.imu);
  e.encoders = std::move(run.encoders);
  e.T_b_p_commanded = std::move(run.T_b_p_commanded);
  e.T_b_p_truth = std::move(run.T_b_p);
  return e;
}

EstimateSetup simulatedSetup(const sim::HexapodScenario& scenario) {
  EstimateSetup setup;
  setup.geometry = scenario.geometry;
  setup.imu_model = scenario.imu;
  setup.rate_hz = scenario.sample_rate_hz;
  // The drawing's values (HexapodScenario::nominal()), never the simulated as-built truth.
  const sim::HexapodNominal drawing = scenario.nominal();
  setup.nominal = fusion::nominalMachineModel(drawing.platform_mass, drawing.platform_inertia, drawing.strut_stiffness,
                                              drawing.strut_damping, drawing.encoder_backlash, drawing.T_p_i.p);
  setup.nominal.sag = {drawing.sag_mass, drawing.sag_stiffness};
  setup.encoder_resolution = drawing.encoder_resolution;
  return setup;
}

EstimateSetup recordedSetup(const Geometry& geometry, const imu::ImuModel& imu_model, double rate_hz,
                            double platform_mass, double strut_stiffness) {
  EstimateSetup s;
  s.geometry = geometry;
  s.imu_model = imu_model;
  s.rate_hz = rate_hz;
  if (platform_mass > 0.0 && strut_stiffness > 0.0) {
    s.nominal = fusion::nominalMachineModel(platform_mass, Vec3::Zero(), strut_stiffness, 0.0, 0.0, geometry.T_p_i.p);
  }
  return s;
}

fusion::CorrectorOptions estimateCorrectorOptions(const EstimateSetup& setup, const EstimateChoices& choices) {
  fusion::CorrectorOptions options =
      fusion::sensorCorrectorOptions(setup.imu_model, setup.rate_hz, choices.band_limit_inverse);
  options.machine = choices.machine ? *choices.machine : setup.nominal;
  if (choices.no_compliance) options.machine = fusion::MachineModel{};  // no flex, sag or backlash model
  options.keep_filter_prior = choices.smooth;
  options.process_force_sigma = choices.process_force_sigma;
  // The encoders' resolution: the machine file's (the data sheet it was commissioned with),
  // else the scenario's drawing; unknown (recorded files, an older machine file): the
  // corrector's default sigma, which the caller reports (encoderResolutionUnknown).
  const double resolution =
      options.machine.encoder_resolution > 0.0 ? options.machine.encoder_resolution : setup.encoder_resolution;
  fusion::deriveEncoderNoise(setup.geometry, resolution, choices.strut_sigma, &options);
  return options;
}

bool encoderResolutionUnknown(const EstimateChoices& choices, const fusion::CorrectorOptions& options) {
  // useEncoderResolution records the resolution it applied: none with the flex model on means none was known
  return choices.strut_sigma <= 0.0 && options.machine.flex.enabled() && !(options.encoder_resolution > 0.0);
}

std::string describeMachine(const fusion::CorrectorOptions& options) {
  const fusion::MachineModel& m = options.machine;
  char text[512];
  if (m.flex.enabled()) {
    std::snprintf(text, sizeof text, "machine model: %s (mean mass/stiffness %.3g s^2, strut sigma %.3g m)",
                  m.source.c_str(), m.flex.mass_over_stiffness.mean(), options.strut_length_sigma);
  } else {
    std::snprintf(text, sizeof text, "machine model: none (no flex model; strut sigma %.3g m)",
                  options.strut_length_sigma);
  }
  return text;
}

std::vector<std::string> EstimateSummary::summaryLines(const std::string& machine_source) const {
  return fusion::estimateSummaryLines(status_counts, fused_published, samples, samples > 0 ? &last : nullptr,
                                      machine_source);
}

EstimateRun::EstimateRun(const Geometry& geometry, const fusion::CorrectorOptions& options, bool with_truth,
                         double rate_hz, const fusion::SmootherOptions* smoother, SmoothedSink smoothed)
    : geometry_(geometry), stepper_(geometry, options), smoothed_sink_(std::move(smoothed)) {
  if (with_truth) table_.emplace(geometry, rate_hz);
  if (smoother != nullptr) {
    smoother_ = std::make_unique<fusion::WindowedRtsSmoother>(geometry, *smoother);
    smoother_->setSink([this](double t, const Pose& T_b_p) { smoothedPose(t, T_b_p); });
    if (with_truth) smoothed_table_.emplace(geometry, rate_hz);
  }
}

EstimateRun::~EstimateRun() = default;

void EstimateRun::smoothedPose(double t, const Pose& T_b_p) {
  // The smoother puts out each cycle once, in time order: the forward samples before t were
  // put out already (or never will be), so they leave the queue.
  while (!pending_.empty() && pending_.front().sample.output.t < t) pending_.pop_front();
  if (pending_.empty() || pending_.front().sample.output.t != t) return;
  Pending& p = pending_.front();
  p.sample.output.T_b_p_fused = T_b_p;
  p.sample.output.p_b_tcp = T_b_p.act(geometry_.p_p_tcp);
  if (smoothed_table_) smoothed_table_->add(p.T_b_p_commanded, p.sample, p.T_b_p_truth);
  if (smoothed_sink_) smoothed_sink_(p.sample, p.T_b_p_truth);
  pending_.pop_front();
}

bool EstimateRun::start(const EstimateInput& first, std::string* why) {
  started_ = stepper_.reset(first.imu, first.encoders, first.T_b_p_commanded, why);
  return started_;
}

const fusion::PipelineSample& EstimateRun::push(const EstimateInput& in) {
  stepper_.step(in.imu, in.encoders, in.T_b_p_commanded, &sample_);
  max_correction_ = std::max(max_correction_, sample_.output.strut_corrections.cwiseAbs().maxCoeff());
  if (table_) table_->add(in.T_b_p_commanded, sample_, in.T_b_p_truth);
  if (smoother_) {
    pending_.push_back({sample_, in.T_b_p_commanded, in.T_b_p_truth});
    smoother_->push(fusion::smootherStep(stepper_.corrector(), sample_.output));
  }
  return sample_;
}

void EstimateRun::flushSmoother() noexcept {
  if (!smoother_) return;
  try {
    smoother_->finish();
  } catch (...) {  // a spill-file error here must not replace the error that stopped the run
  }
}

EstimateSummary EstimateRun::finish() {
  EstimateSummary s;
  s.ok = started_;
  s.status_counts = stepper_.statusCounts();
  s.samples = stepper_.steps();
  s.fused_published = stepper_.fusedPublished();
  s.max_correction = max_correction_;
  s.last = sample_.output;
  if (table_) s.table = table_->finish(&s.message);
  if (smoother_) {
    smoother_->finish();
    if (smoothed_table_) {
      fusion::ErrorRow row = smoothed_table_->finish(&s.message)[3];  // the fused slot holds the smoothed pose
      row.id = "fused_smoothed";
      row.estimate = "hexapose fused + windowed RTS smoother";
      s.table.push_back(row);
    }
  }
  return s;
}

EstimateSource sourceOf(const SimulatedEstimate& e) {
  return [&e, k = size_t{0}](EstimateInput* in) mutable {
    if (k >= e.imu.size()) return false;
    *in = {e.imu[k], e.encoders[k], e.T_b_p_commanded[k], e.T_b_p_truth[k]};
    return ++k, true;
  };
}

EstimateSummary runEstimate(const Geometry& geometry, const fusion::CorrectorOptions& options, bool with_truth,
                            double rate_hz, const EstimateSource& source, const EstimateSink& sink,
                            const EstimateProgress& progress, int64_t progress_every,
                            const fusion::SmootherOptions* smoother, const SmoothedSink& smoothed) {
  EstimateRun run(geometry, options, with_truth, rate_hz, smoother, smoothed);
  EstimateInput in;
  EstimateSummary failed;
  if (!source(&in)) {
    failed.message = "need at least 2 synchronous samples of imu, encoders and commanded poses";
    return failed;
  }
  if (!run.start(in, &failed.message)) return failed;
  int64_t n = 0;
  try {
    while (source(&in)) {
      const fusion::PipelineSample& out = run.push(in);
      if (sink) sink(in, out);
      if (progress && ++n % progress_every == 0) progress(n);
    }
  } catch (...) {
    run.flushSmoother();  // the rows before a bad one reach the smoothed sink too, then the error
    throw;
  }
  EstimateSummary summary = run.finish();
  if (summary.samples == 0) {
    failed.message = "need at least 2 synchronous samples of imu, encoders and commanded poses";
    return failed;
  }
  return summary;
}

EstimateSummary runEstimateInMemory(const Geometry& geometry, const fusion::CorrectorOptions& options, double rate_hz,
                                    std::span<const imu::ImuSample> imu, std::span<const StrutLengths> encoders,
                                    std::span<const Pose> T_b_p_commanded, std::span<const Pose> T_b_p_truth,
                                    std::vector<fusion::PipelineSample>* samples) {
  EstimateSummary s;
  fusion::PipelineResult r = fusion::runPipeline(geometry, options, {imu, encoders, T_b_p_commanded});
  if (!r.ok()) {
    s.message = r.message;
    return s;
  }
  s.ok = true;
  s.status_counts = r.status_counts;
  s.samples = static_cast<int64_t>(r.samples.size());
  for (const fusion::PipelineSample& p : r.samples) {
    s.fused_published += p.output.fused_published ? 1 : 0;
    s.max_correction = std::max(s.max_correction, p.output.strut_corrections.cwiseAbs().maxCoeff());
  }
  s.last = r.samples.back().output;
  if (!T_b_p_truth.empty()) s.table = fusion::errorTable(geometry, r, T_b_p_truth, T_b_p_commanded, rate_hz);
  if (samples != nullptr) *samples = std::move(r.samples);
  return s;
}

}  // namespace hexapose::experiments
