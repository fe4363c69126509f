#pragma once
/// Offline run of the whole pipeline over a recorded or simulated experiment, and the error
/// table that compares each estimate with the truth. The per-sample work is exactly the
/// controller's (PoseCorrector::step); this adds the bookkeeping a test engineer needs.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "hexapose/fusion/pose_corrector.hpp"
#include "hexapose/imu/sensor_model.hpp"

namespace hexapose::fusion {

/// Synchronous samples of one experiment, all of the same length n >= 2; sample 0 must be
/// at rest (the corrector starts from the FK of encoders[0]).
struct ExperimentData {
  std::span<const imu::ImuSample> imu;
  std::span<const StrutLengths> encoders;  ///< measured strut lengths [m]
  std::span<const Pose> T_b_p_commanded;   ///< commanded platform poses
};

struct PipelineSample {
  CorrectorStatus status = CorrectorStatus::Ok;
  CorrectorOutput output;
  Pose T_b_p_encoder_only;  ///< FK of the encoders seeded by the previous FK (status quo)
  int encoder_only_iterations = 0;
  Pose T_b_p_imu_only;  ///< strapdown from the initial pose, no encoder update
};

struct PipelineResult {
  std::vector<PipelineSample> samples;    ///< n - 1 entries, for samples 1..n-1
  CorrectorStatusCounts status_counts{};  ///< per CorrectorStatus
  bool ok() const { return !samples.empty(); }
  std::string message;  ///< why the run could not start, when !ok()
};

/// Runs the corrector over the data. Never throws for numerical trouble: statuses are
/// counted, and an empty result says why it could not start. The in-memory form of
/// PipelineStepper (the same steps, every sample kept).
PipelineResult runPipeline(const Geometry& geometry, const CorrectorOptions& options, const ExperimentData& data);

/// Commanded strut lengths -> commanded platform poses by forward kinematics, each seeded
/// by the previous solution (the home pose first), as for a recorded experiment.
class CommandedPoses {
 public:
  explicit CommandedPoses(const Geometry& geometry) : geometry_(geometry), seed_(geometry.T_b_p_home) {}
  /// The pose of `lengths`; on a failed FK the summary says so and *T_b_p is the last seed.
  FkSummary next(const StrutLengths& lengths, Pose* T_b_p);

 private:
  Geometry geometry_;
  Pose seed_;
};

/// The pipeline one sample at a time, with O(1) state: the controller's PoseCorrector plus
/// the two references (FK of the encoders seeded by the previous FK; IMU strapdown alone from
/// the initial pose). A record of any length streams through it.
class PipelineStepper {
 public:
  PipelineStepper(const Geometry& geometry, const CorrectorOptions& options);
  /// Starts at sample 0 (at rest). False, with the reason in *why, when the FK of the
  /// first encoder sample does not converge.
  bool reset(const imu::ImuSample& imu, const StrutLengths& encoders, const Pose& T_b_p_commanded,
             std::string* why = nullptr);
  /// One sample after reset(); counts its status. Allocation-free.
  void step(const imu::ImuSample& imu, const StrutLengths& encoders, const Pose& T_b_p_commanded, PipelineSample* out);
  /// Per CorrectorStatus, over the steps so far.
  const CorrectorStatusCounts& statusCounts() const { return status_counts_; }
  int64_t steps() const { return steps_; }
  int64_t fusedPublished() const { return fused_published_; }
  /// The controller's corrector (e.g. for fusion::smootherStep after each step()).
  const PoseCorrector& corrector() const { return corrector_; }

 private:
  Geometry geometry_;
  CorrectorOptions options_;
  PoseCorrector corrector_;
  PoseEkf imu_only_;
  Pose T_b_p_encoder_;
  Pose T_i_p_;
  CorrectorStatusCounts status_counts_{};
  int64_t steps_ = 0, fused_published_ = 0;
};

/// RMS and worst error of one estimate against the truth, over the samples given.
struct ErrorRow {
  std::string estimate;                           ///< the printed label
  std::string id;                                 ///< the JSON row name (commanded, encoder_fk, ...)
  double position_rms = 0.0, position_max = 0.0;  ///< TCP position [m]
  double rotation_rms = 0.0, rotation_max = 0.0;  ///< attitude [rad]
  /// RMS of the error above 20 Hz (4th-order zero-phase Butterworth high-pass, zero_phase.hpp)
  /// [m], [rad]; NaN when no sample rate was given.
  double position_hp20_rms = NAN, rotation_hp20_rms = NAN;
  double mean_fk_iterations = -1.0;  ///< -1 where no FK is involved
};

/// The error row of one estimate series against the truth (same length): TCP position error
/// and attitude error Log(R_truth^T R), with the hp20 figures when rate_hz > 0.
ErrorRow errorRow(const Geometry& geometry, const std::string& id, const std::string& label,
                  std::span<const Pose> T_b_p_estimate, std::span<const Pose> T_b_p_truth, double rate_hz = 0.0);

/// TCP errors of: commanded (the uncorrected machine), encoder FK alone, IMU strapdown alone,
/// and the fused estimate, against the truth poses (n entries, as the data); rows with ids
/// commanded, encoder_fk, imu_strapdown, fused. With rate_hz > 0 the hp20 columns too.
std::vector<ErrorRow> errorTable(const Geometry& geometry, const PipelineResult& result,
                                 std::span<const Pose> T_b_p_truth, std::span<const Pose> T_b_p_commanded,
                                 double rate_hz = 0.0);

/// The error table accumulated one sample at a time, in O(1) memory: RMS, max and mean FK
/// iterations on the fly; the hp20 columns by the same zero-phase filter as errorTable (the
/// forward pass of the 4th-order Butterworth runs as the samples come, its output is spilled
/// to a temporary file, and finish() runs the backward pass over that file from its end).
/// Its table equals errorTable's on the same samples (hp20 to rounding: the sum runs in the
/// opposite order).
class ErrorTableAccumulator {
 public:
  /// rate_hz <= 40: no hp20 columns (NaN), as errorTable.
  ErrorTableAccumulator(const Geometry& geometry, double rate_hz);
  ~ErrorTableAccumulator();
  ErrorTableAccumulator(const ErrorTableAccumulator&) = delete;
  ErrorTableAccumulator& operator=(const ErrorTableAccumulator&) = delete;
  /// One sample (1..n-1 of the data) with its commanded and true pose.
  void add(const Pose& T_b_p_commanded, const PipelineSample& sample, const Pose& T_b_p_truth);
  /// Rows commanded, encoder_fk, imu_strapdown, fused, as errorTable. Call once. The table
  /// has NaN hp20 columns, and *why says so, when the spill file cannot be written or read.
  std::vector<ErrorRow> finish(std::string* why = nullptr);
  int64_t samples() const { return n_; }

  static constexpr int kChannels = 24;  ///< 4 estimates x (3 position + 3 attitude errors)
  using Channels = std::array<double, kChannels>;

 private:
  void forward(const Channels& x);

  Geometry geometry_;
  double rate_hz_;
  int64_t n_ = 0;
  double sum_sq_[8] = {}, max_[8] = {};  // per estimate: position, attitude
  double encoder_iterations_ = 0.0, fused_iterations_ = 0.0;
  // hp20: the first pad + 1 samples (the head padding reflects them), the last pad + 1 (the
  // tail padding), the forward filter's state, and the spill of its output.
  size_t pad_ = 0;
  std::vector<Channels> head_, tail_;
  size_t tail_next_ = 0;
  struct Section {
    double s1 = 0.0, s2 = 0.0;
  };
  std::array<std::array<Section, 2>, kChannels> state_{};
  bool started_ = false;
  std::FILE* spill_ = nullptr;
  std::vector<Channels> spill_buffer_;
  int64_t spilled_ = 0;
  bool spill_failed_ = false;
};

/// Header-comment lines for an estimate record: the integrity monitor's statuses (how many
/// cycles published the fused pose, how many fell back to the encoder FK, how many were held
/// at rest: CorrectorOutput::stationary_cycles) and the final
/// backlash offsets [um] and compliance scales (1 + c_k) the filter identified.
std::vector<std::string> estimateSummaryLines(const PipelineResult& result, const std::string& machine_source);
/// The same lines from the counts a PipelineStepper keeps and the last sample's output.
std::vector<std::string> estimateSummaryLines(const CorrectorStatusCounts& status_counts, int64_t fused_published,
                                              int64_t samples, const CorrectorOutput* last,
                                              const std::string& machine_source);

/// The table as JSON: an array with one object per row, {"row", "pos_rms_m", "pos_max_m",
/// "rot_rms_rad", "rot_max_rad", "pos_hp20_rms_m", "rot_hp20_rms_rad"} (NaN as null).
std::string errorTableJson(const std::vector<ErrorRow>& table);

/// The table as the text `estimate` prints: "TCP error against the truth:", then a Markdown
/// table of pos RMS / max [um], rot RMS / max [urad] and the mean FK iterations per row.
std::string errorTableText(const std::vector<ErrorRow>& table);

}  // namespace hexapose::fusion

namespace hexapose::fusion {

/// EKF noise settings from a sensor model, as an engineer reads them off the data sheet:
/// white-noise densities (plus the quantisation step q as white noise of density
/// q / sqrt(12 rate)), bias random walks (a Gauss-Markov instability sigma_b, tau counts as a
/// walk of sigma_b sqrt(2 / tau)), and initial bias sigmas of twice the largest residual bias.
EkfOptions ekfOptionsFromImuModel(const imu::ImuModel& model, double rate_hz);

/// Group delay [s] of the accelerometer's band limit as the sensor model samples it
/// (imu::bandLimitGroupDelay), the value for CorrectorOptions::imu_delay.
double imuGroupDelay(const imu::ImuModel& model, double rate_hz);

/// The 3-tap FIR that undoes the accelerometer's band limit (imu::bandLimitInverseFir), the
/// value for CorrectorOptions::imu_band_limit_inverse.
std::array<double, 3> imuBandLimitInverse(const imu::ImuModel& model, double rate_hz);

/// The corrector options a sensor sets, the rest default: the EKF noise (ekfOptionsFromImuModel),
/// imu_delay (imuGroupDelay), the ranges and, with band_limit_inverse, imu_band_limit_inverse
/// (imuBandLimitInverse). What `hexapose estimate`, the closed loop and Python start from.
CorrectorOptions sensorCorrectorOptions(const imu::ImuModel& model, double rate_hz, bool band_limit_inverse = false);

}  // namespace hexapose::fusion
