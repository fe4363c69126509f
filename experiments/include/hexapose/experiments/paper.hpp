#pragma once
/// Section 4 of the paper (issue 5) on simulated strut-100mm runs: every row reduces the same
/// runs, with the error model from the scenario and sensor files (never the plant's truth):
///   (1) no correction: the static zero taken at power-on (mean of the first
///       PaperOptions::power_on_window_s of the zero-input record) removed, trapezoid
///   (2) (1) + velocity reconstruction, eqs. (8)-(9) over the record (it starts and ends at rest)
///   (3) FIR + bias removal with the drift model of eq. (2) fitted to the zero-input record
///       + reconstruction: the paper's full chain
///   (4) FIR + bias model + the Kalman/RTS smoother with the rest periods as zero velocity
///   (5) (4) + the encoder fused (encoder-aided smoother)
///   (6) the encoder alone
/// Each row's figures come from the error e = estimate - truth (truth on the first sample's
/// origin): RMS over all samples of all runs, RMS of the final sample, RMS of the band above
/// band_split_hz (e minus its zero-phase low-pass, the filter's edges dropped) and RMS over
/// the final rest (from the end of the move + 0.5 s).
///
/// The bias fit (imu::fitBiasModel, hexapose::imu_fit, Ceres) is the caller's: this library
/// joins sim and fusion only, so the call is
///   zero = paperZeroInput(s, seed); fit = imu::fitBiasModel(zero.t, zero.a);
///   result = runPaper(s, fit.model, powerOnZero(zero, o), o);
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hexapose/core/enum_table.hpp"
#include "hexapose/imu/bias_model.hpp"
#include "hexapose/sim/strut_bed.hpp"

namespace hexapose::experiments {

/// The error-model terms ablateTerm can switch off, in the order help texts list them.
std::span<const char* const> ablationTerms();

/// Switches one error term of the scenario off (sensor, vibration or encoder; see
/// ablationTerms). Returns false, and leaves the scenario as it was, for an unknown term.
bool ablateTerm(std::string_view term, sim::StrutBedScenario* scenario);

struct PaperOptions {
  int runs = 20;
  uint64_t seed = 0;
  double power_on_window_s = 10.0;  ///< the static zero of row 1: mean over [0, this) of the zero-input record [s]
  double band_split_hz = 20.0;      ///< the high band of PaperRow::high_rms_m starts here [Hz]
  bool keep_first_run = true;       ///< fill PaperResult::first_run (the figures' data)
  bool isValid(std::string* why) const;
};

/// Axis 1 of the zero-input record (power-on, zero_input_duration at zero_input_rate_hz),
/// seeded as `simulate` seeds it (sim::runSeed(seed, -1)).
struct PaperZeroInput {
  std::vector<double> t;  ///< [s] since power-on
  std::vector<double> a;  ///< measured acceleration along the axis [m/s^2]
};
PaperZeroInput paperZeroInput(const sim::StrutBedScenario& scenario, uint64_t seed);

/// Mean of a over t < window_s (the first sample alone when none is earlier) [m/s^2];
/// NaN for an empty record.
double powerOnZero(const PaperZeroInput& zero, double window_s);

/// Encoder 1-sigma from its data sheet [m]: sqrt(resolution^2 / 12 + backlash^2 / 4).
double encoderSigma(const sim::StrutBedScenario& scenario);

struct PaperRow {
  int row = 0;
  std::string method;
  std::optional<double> paper_rms_m;  ///< the paper's figure where it gives one
  double rms_m = 0.0, end_rms_m = 0.0, high_rms_m = 0.0, rest_rms_m = 0.0;
};

/// Run 1's series for the figures (all on the truth's origin): t [s], velocities [m/s],
/// positions [m].
struct PaperFirstRun {
  std::vector<double> t, v_true, x_true, v_none, v_linear, v_full;
  std::vector<double> x_none, x_linear, x_full, x_smoother, x_encoder_aided, x_encoder;
  /// Column names and series in the order of `paper --plots DIR/run1.csv`.
  std::vector<std::string> columns() const;
  std::vector<const std::vector<double>*> series() const;
};

enum class PaperStatus {
  Ok,
  InvalidInput,      ///< options or scenario invalid (message says which)
  SimulationFailed,  ///< a run's plant integration failed
  ReductionFailed,   ///< a row's reduction failed on a run
};
inline constexpr EnumName<PaperStatus> kPaperStatusNames[] = {
    {PaperStatus::Ok, "ok"},
    {PaperStatus::InvalidInput, "invalid_input"},
    {PaperStatus::SimulationFailed, "simulation_failed"},
    {PaperStatus::ReductionFailed, "reduction_failed"},
};
HEXAPOSE_ENUM_TABLE(PaperStatus, kPaperStatusNames, ReductionFailed);
using ::hexapose::toString;

struct PaperResult {
  PaperStatus status = PaperStatus::Ok;
  std::string message;  ///< one line when status != Ok
  bool ok() const { return status == PaperStatus::Ok; }
  std::vector<PaperRow> rows;  ///< rows 1..6
  PaperFirstRun first_run;     ///< when options.keep_first_run
};

/// Runs the rows over options.runs runs of `scenario`. bias_model: eq. (2) fitted to the
/// zero-input record on the power-on clock; static_zero: row 1's zero [m/s^2].
PaperResult runPaper(const sim::StrutBedScenario& scenario, const imu::BiasModel& bias_model, double static_zero,
                     const PaperOptions& options);

/// The targets of issue 5 on the rows of runPaper.
struct PaperTargets {
  double row2_reduction = 0.0, row3_reduction = 0.0;  ///< 1 - rms / rms(row 1)
  bool row2_met = false, row3_met = false;            ///< reductions >= 49 % and 59 % (the paper's)
  double row4_over_row3 = 0.0;
  bool row4_met = false;  ///< <= 0.5
  double encoder_rest_rms_m = 0.0, row5_over_encoder = 0.0;
  bool row5_met = false;  ///< row 5 rms <= 1.5 x the encoder's static accuracy (rest rms)
  double high_ratio = 0.0;
  bool high_met = false;  ///< row 5 above the band split <= 0.1 x the encoder alone's
};
/// Precondition: rows are the six of runPaper.
PaperTargets paperTargets(std::span<const PaperRow> rows);

}  // namespace hexapose::experiments
