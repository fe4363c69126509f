#pragma once
/// The closed loop (issue 10): the simulated hexapod plant (sim::runHexapod) with a servo
/// controller inside its 1 kHz cycle that runs fusion::PoseCorrector on the IMU and encoder
/// samples of that cycle and fusion::CorrectionLaw on its fused pose error, and hands the
/// strut corrections back to the plant (applied from the next cycle on, through the servo).
/// The controller is built only from what a controller knows: the scenario's nominal
/// (drawing) values, or a machine file's MachineModel; never the plant's as-built truth.
///
/// Each call runs the plant twice on the same seed: open loop (no controller) and closed
/// loop, and compares the true TCP of both with the commanded TCP.
///
/// Contour error (the error normal to the path): at sample i with commanded TCP c_i and the
/// true TCP x_i, the tangent is t = c' / |c'| and the binormal b = c' x c'' / |c' x c''|
/// (central differences of the commanded TCP path). The contour error is the distance of x_i
/// from the tangent line through c_i measured in the path's osculating plane,
/// |(x_i - c_i) . (b x t)|; where the path is straight (|c' x c''| < 1e-9 |c'|^3, e.g. a line
/// move) it is the full distance from the tangent line, |(x_i - c_i) - ((x_i - c_i) . t) t|.
/// Samples where the commanded TCP speed is below 1 mm/s (rests) are left out.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hexapose/fusion/correction_law.hpp"
#include "hexapose/fusion/machine_model.hpp"
#include "hexapose/fusion/pose_corrector.hpp"
#include "hexapose/sim/hexapod.hpp"

namespace hexapose::experiments {

struct ClosedLoopOptions {
  fusion::CorrectionLawOptions law;  ///< sample_period and servo bandwidth are set from the scenario
  /// The controller's machine model; empty: nominalMachineModel from the scenario's nominal
  /// platform mass, inertia, strut stiffness and damping.
  std::optional<fusion::MachineModel> machine;
  double strut_length_sigma = 0.0;  ///< CorrectorOptions::strut_length_sigma [m]; 0: resolution / sqrt(12)
  double min_gain_margin_db = 6.0;  ///< refuse a law below this
  double min_phase_margin_deg = 45.0;
  bool apply_corrections = true;  ///< false: the controller runs but hands back zero corrections
  bool run_open_loop = true;      ///< false: only the closed loop (the uncorrected row is then absent)
  bool isValid(std::string* why) const;
};

enum class ClosedLoopStatus {
  Ok,
  InvalidInput,      ///< options, scenario or machine model invalid (message says which)
  NoPlatformModel,   ///< no platform mass / strut stiffness to build the controller's model
  MarginsRefused,    ///< the law's stability margins are below the required ones
  SimulationFailed,  ///< the plant's integration failed
  EstimatorFailed,   ///< the corrector could not start (FK of the first encoders)
};

/// The names before issue 13 were kebab-case (`margins-refused`): still parsed, never written.
inline constexpr EnumName<ClosedLoopStatus> kClosedLoopStatusNames[] = {
    {ClosedLoopStatus::Ok, "ok"},
    {ClosedLoopStatus::InvalidInput, "invalid_input", "invalid-input"},
    {ClosedLoopStatus::NoPlatformModel, "no_platform_model", "no-platform-model"},
    {ClosedLoopStatus::MarginsRefused, "margins_refused", "margins-refused"},
    {ClosedLoopStatus::SimulationFailed, "simulation_failed", "simulation-failed"},
    {ClosedLoopStatus::EstimatorFailed, "estimator_failed", "estimator-failed"},
};
HEXAPOSE_ENUM_TABLE(ClosedLoopStatus, kClosedLoopStatusNames, EstimatorFailed);
using ::hexapose::toString;

/// One row of the TCP error table: true TCP against the commanded TCP.
struct TcpErrorRow {
  std::string name;  ///< "tcp_uncorrected" or "tcp_corrected"
  double pos_rms_m = 0.0, pos_max_m = 0.0;
  double rot_rms_rad = 0.0, rot_max_rad = 0.0;
  double contour_rms_m = 0.0;  ///< error normal to the path (definition above)
  int contour_samples = 0;     ///< samples counted in contour_rms_m
};

struct ClosedLoopResult {
  ClosedLoopStatus status = ClosedLoopStatus::Ok;
  std::string message;  ///< one line when status != Ok
  bool ok() const { return status == ClosedLoopStatus::Ok; }
  fusion::LoopMargins margins;
  fusion::MachineModel machine;       ///< the model the controller used
  double compliance_tolerance = 0.0;  ///< the law's static sag tolerance in use (CorrectionLaw::complianceTolerance)
  sim::HexapodRunResult open_loop;    ///< empty when !options.run_open_loop
  sim::HexapodRunResult closed_loop;
  std::vector<StrutLengths> corrections;                         ///< handed back at each cycle [m]
  std::vector<Pose> T_b_p_fused;                                 ///< the controller's fused pose at each cycle
  std::vector<TcpErrorRow> table;                                ///< tcp_uncorrected (if run), tcp_corrected
  fusion::CorrectorStatusCounts corrector_status_counts{};       ///< per fusion::CorrectorStatus
  EnumArray<fusion::CorrectionStatus, int> law_status_counts{};  ///< per fusion::CorrectionStatus
  double open_loop_speed = 0.0;                                  ///< simulated seconds per wall-clock second
  double closed_loop_speed = 0.0;                                ///< same, with the controller in the loop
  /// The same per second of this process's CPU time (what a shared machine cannot slow down).
  double open_loop_speed_cpu = 0.0, closed_loop_speed_cpu = 0.0;
};

/// The law's loop plant from the scenario's nominal servo bandwidth, modes and damping.
fusion::LoopPlant nominalLoopPlant(const sim::HexapodScenario& scenario);

/// Runs open and closed loop on `seed` (run 0). Never throws for bad input or numerical
/// trouble: the status and message say what went wrong; a refused loop is not simulated.
ClosedLoopResult runClosedLoop(const sim::HexapodScenario& scenario, uint64_t seed, const ClosedLoopOptions& options);

/// True TCP (of T_b_p_truth) against the commanded TCP (of T_b_p_commanded), p_p_tcp the
/// tool offset; the contour error as defined above, from the commanded TCP path.
TcpErrorRow tcpErrorRow(const std::string& name, const std::vector<Pose>& T_b_p_truth,
                        const std::vector<Pose>& T_b_p_commanded, const Vec3& p_p_tcp, double sample_period);

}  // namespace hexapose::experiments
