#pragma once
/// Offline run of the whole pipeline over a recorded or simulated experiment, and the error
/// table that compares each estimate with the truth. The per-sample work is exactly the
/// controller's (PoseCorrector::step); this adds the bookkeeping a test engineer needs.
#include <cmath>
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
  std::vector<PipelineSample> samples;            ///< n - 1 entries, for samples 1..n-1
  int status_counts[kCorrectorStatusCount] = {};  ///< per CorrectorStatus
  bool ok() const { return !samples.empty(); }
  std::string message;  ///< why the run could not start, when !ok()
};

/// Runs the corrector over the data. Never throws for numerical trouble: statuses are
/// counted, and an empty result says why it could not start.
PipelineResult runPipeline(const Geometry& geometry, const CorrectorOptions& options, const ExperimentData& data);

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

/// Header-comment lines for an estimate record: the integrity monitor's statuses (how many
/// cycles published the fused pose, how many fell back to the encoder FK) and the final
/// backlash offsets [um] and compliance scales (1 + c_k) the filter identified.
std::vector<std::string> estimateSummaryLines(const PipelineResult& result, const std::string& machine_source);

/// The table as JSON: an array with one object per row, {"row", "pos_rms_m", "pos_max_m",
/// "rot_rms_rad", "rot_max_rad", "pos_hp20_rms_m", "rot_hp20_rms_rad"} (NaN as null).
std::string errorTableJson(const std::vector<ErrorRow>& table);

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

}  // namespace hexapose::fusion
