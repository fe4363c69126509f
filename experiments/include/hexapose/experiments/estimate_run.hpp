#pragma once
/// The `estimate` experiment as library code (issues 13 and 15): what the estimator may know
/// about an experiment (the setup), how a simulated or recorded one is built, the corrector
/// options from it, and the run itself, one sample at a time with O(1) state: the
/// controller's PoseCorrector with the encoder-only FK and IMU-only strapdown references
/// (fusion::PipelineStepper) and the error table accumulated on the fly
/// (fusion::ErrorTableAccumulator). A record of any length streams through it; the
/// in-memory form (fusion::runPipeline + fusion::errorTable) gives the same table.
#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hexapose/fusion/machine_model.hpp"
#include "hexapose/fusion/pipeline.hpp"
#include "hexapose/fusion/pose_corrector.hpp"
#include "hexapose/fusion/strut_smoother.hpp"
#include "hexapose/sim/hexapod.hpp"

namespace hexapose::experiments {

/// What the estimator may know about one experiment: the drawing, never a value only the
/// simulator knows (the simulated as-built plant differs from the drawing on purpose).
struct EstimateSetup {
  std::string description;
  Geometry geometry;
  imu::ImuModel imu_model;
  double rate_hz = 0.0;  ///< sample rate [Hz]
  /// The nominal machine model (the drawing); flex disabled when nothing is known.
  fusion::MachineModel nominal;
  double encoder_resolution = 0.0;  ///< [m], 0 = unknown
};

/// One synchronous sample of an experiment.
struct EstimateInput {
  imu::ImuSample imu;
  StrutLengths encoders = StrutLengths::Zero();  ///< measured strut lengths [m]
  Pose T_b_p_commanded;
  Pose T_b_p_truth;  ///< reference pose; used only when the run has a truth
};

/// A simulated experiment: its setup from the scenario's drawing (HexapodScenario::nominal()),
/// its samples from the plant, all in memory (a scenario lasts seconds).
struct SimulatedEstimate {
  bool ok = false;
  std::string message;  ///< why the simulation failed, when !ok
  EstimateSetup setup;
  std::vector<imu::ImuSample> imu;
  std::vector<StrutLengths> encoders;
  std::vector<Pose> T_b_p_commanded, T_b_p_truth;
};

/// The setup of a simulated experiment: the scenario's drawing (HexapodScenario::nominal()),
/// never its as-built truth.
EstimateSetup simulatedSetup(const sim::HexapodScenario& scenario);

/// Runs the plant of `scenario` with `seed` and keeps what an estimator may see.
SimulatedEstimate simulateForEstimate(const sim::HexapodScenario& scenario, uint64_t seed);

/// The setup of a recorded experiment: its geometry and IMU model, the record's rate, and
/// (when both are > 0) a nominal compliance model from the platform mass [kg] and one
/// strut's stiffness [N/m]; otherwise no flex model.
EstimateSetup recordedSetup(const Geometry& geometry, const imu::ImuModel& imu_model, double rate_hz,
                            double platform_mass = 0.0, double strut_stiffness = 0.0);

/// What the user chose on top of the setup.
struct EstimateChoices {
  std::optional<fusion::MachineModel> machine;  ///< a machine file's model; empty: setup.nominal
  bool no_compliance = false;                   ///< no flex, sag or backlash model at all
  double strut_sigma = 0.0;  ///< [m]; 0: resolution / sqrt(12) with the flex model, the default without
  bool smooth = false;       ///< keep the filter's priors for the smoother (CorrectorOptions::keep_filter_prior)
  double process_force_sigma = 0.0;  ///< [N] CorrectorOptions::process_force_sigma; 0: none
  bool band_limit_inverse = false;   ///< CorrectorOptions::imu_band_limit_inverse from the sensor's band limit
};

/// The corrector options of an estimate: EKF noise and the IMU group delay from the IMU
/// model at the setup's rate, the IMU ranges, the machine model, the strut sigma (the
/// choice's; else resolution / sqrt(12) with the flex model, the resolution from the machine
/// file or else the setup). The caller checks isValid().
fusion::CorrectorOptions estimateCorrectorOptions(const EstimateSetup& setup, const EstimateChoices& choices);

/// True when the flex model runs but nothing states the encoders' resolution (recorded files
/// with a machine file that has no `encoder_resolution`), so the strut sigma is the
/// corrector's default (20 um), far wider than the encoders: the caller says so.
bool encoderResolutionUnknown(const EstimateChoices& choices, const fusion::CorrectorOptions& options);

/// The line `estimate` prints about the machine model: its source and mean mass/stiffness
/// [s^2] with the flex model, "none" without, and the strut sigma [m].
std::string describeMachine(const fusion::CorrectorOptions& options);

/// What a run leaves after its last sample.
struct EstimateSummary {
  bool ok = false;
  std::string message;                  ///< why the run could not start, or a hp20 warning
  std::vector<fusion::ErrorRow> table;  ///< empty without a truth
  fusion::CorrectorStatusCounts status_counts{};
  int64_t samples = 0;  ///< steps after the first sample
  int64_t fused_published = 0;
  double max_correction = 0.0;   ///< largest |dl| fed back [m]
  fusion::CorrectorOutput last;  ///< the last step's output
  /// Header/trailer lines of estimate.csv (fusion::estimateSummaryLines).
  std::vector<std::string> summaryLines(const std::string& machine_source) const;
};

/// Receives each smoothed sample (the forward sample of that cycle with the smoothed pose as
/// T_b_p_fused and p_b_tcp), in time order, with its truth.
using SmoothedSink = std::function<void(const fusion::PipelineSample& smoothed, const Pose& T_b_p_truth)>;

/// The run, one sample at a time: start() with sample 0 (at rest), push() every later one,
/// finish() once. Holds O(1) state whatever the record's length; with a smoother, O(its
/// window) more (fusion::WindowedRtsSmoother, and the forward samples of the open window).
class EstimateRun {
 public:
  /// `smoother`: run fusion::WindowedRtsSmoother over the filter (options.keep_filter_prior
  /// must be set), its poses to `smoothed`, and a fused_smoothed row in the table.
  EstimateRun(const Geometry& geometry, const fusion::CorrectorOptions& options, bool with_truth, double rate_hz,
              const fusion::SmootherOptions* smoother = nullptr, SmoothedSink smoothed = {});
  ~EstimateRun();
  /// False, with the reason in *why, when the first sample cannot start the corrector.
  bool start(const EstimateInput& first, std::string* why = nullptr);
  /// One sample; the returned reference is valid until the next push().
  const fusion::PipelineSample& push(const EstimateInput& in);
  EstimateSummary finish();
  /// When a run stops early (an input error): smooths the open window, so that every sample
  /// pushed so far reaches the smoothed sink; its own errors are swallowed (the caller reports
  /// the one that stopped the run). No-op without a smoother.
  void flushSmoother() noexcept;

 private:
  struct Pending {
    fusion::PipelineSample sample;
    Pose T_b_p_commanded, T_b_p_truth;
  };
  void smoothedPose(double t, const Pose& T_b_p);

  Geometry geometry_;
  fusion::PipelineStepper stepper_;
  std::optional<fusion::ErrorTableAccumulator> table_, smoothed_table_;
  std::unique_ptr<fusion::WindowedRtsSmoother> smoother_;
  SmoothedSink smoothed_sink_;
  std::deque<Pending> pending_;
  fusion::PipelineSample sample_;
  double max_correction_ = 0.0;
  bool started_ = false;
};

/// Yields the next sample into *in; false at the end (a reader may throw on bad input).
using EstimateSource = std::function<bool(EstimateInput* in)>;
/// Receives every sample after the first with its pipeline output (e.g. writes a CSV row).
using EstimateSink = std::function<void(const EstimateInput& in, const fusion::PipelineSample& out)>;
/// Called every `progress_every` samples with the count so far.
using EstimateProgress = std::function<void(int64_t samples)>;

/// The samples of a simulated experiment one by one (the experiment must outlive the source).
EstimateSource sourceOf(const SimulatedEstimate& e);

/// The whole streamed run: the first sample from `source` starts it, every later one is
/// pushed and handed to `sink`. An exception from source or sink propagates (the samples
/// before it have reached the sink, and with a smoother the smoothed sink: EstimateRun::flushSmoother).
EstimateSummary runEstimate(const Geometry& geometry, const fusion::CorrectorOptions& options, bool with_truth,
                            double rate_hz, const EstimateSource& source, const EstimateSink& sink = {},
                            const EstimateProgress& progress = {}, int64_t progress_every = 4096,
                            const fusion::SmootherOptions* smoother = nullptr, const SmoothedSink& smoothed = {});

/// The same run in memory (fusion::runPipeline + fusion::errorTable over the whole record):
/// the reference the streamed run is tested against. With an empty truth no table.
EstimateSummary runEstimateInMemory(const Geometry& geometry, const fusion::CorrectorOptions& options, double rate_hz,
                                    std::span<const imu::ImuSample> imu, std::span<const StrutLengths> encoders,
                                    std::span<const Pose> T_b_p_commanded, std::span<const Pose> T_b_p_truth,
                                    std::vector<fusion::PipelineSample>* samples = nullptr);

}  // namespace hexapose::experiments
