#pragma once
/// The forward-kinematics benchmark behind `hexapose fk-bench`: scenarios of (true pose,
/// lengths, seed) cases, and a harness that runs every solver on the same cases and reports
/// time per solve, iterations, accuracy against the true pose, failures and heap allocations.
///
/// Pose errors use the right perturbation T = T_true * Exp(xi), xi = (rho, phi) (pose.hpp):
/// position error |rho| [m], rotation error |phi| [rad].
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hexapose/core/enum_table.hpp"
#include "hexapose/fk_peers/solver.hpp"
#include "hexapose/kinematics/assembly_modes.hpp"

namespace hexapose::fk_peers {

enum class Scenario {
  Tracking,  ///< seed = true pose moved by one 1 kHz control cycle (1 mm, 1 mrad)
  Cold,      ///< seed = home pose; poses over home +-100 mm, +-15 deg roll/pitch/yaw
  Imu,       ///< seed = true pose plus an IMU-like error (0.5 mm, 0.5 mrad by default)
  Stress,    ///< near the stroke limits (seed home) and near singular poses (seed as imu)
};

inline constexpr EnumName<Scenario> kScenarioNames[] = {
    {Scenario::Tracking, "tracking"},
    {Scenario::Cold, "cold"},
    {Scenario::Imu, "imu"},
    {Scenario::Stress, "stress"},
};
HEXAPOSE_ENUM_TABLE(Scenario, kScenarioNames, Stress);
using ::hexapose::toString;

struct ScenarioOptions {
  int poses = 1000;                             ///< cases per scenario
  std::uint64_t seed = 1;                       ///< random seed (the cases are a pure function of it)
  double tracking_position = 1e-3;              ///< seed offset of one control cycle [m]
  double tracking_rotation = 1e-3;              ///< [rad]
  double cold_position = 0.1;                   ///< +- range per axis around home [m]
  double cold_rotation = 0.2617993877991494;    ///< +- range of roll, pitch, yaw [rad] (15 deg)
  double imu_position = 0.5e-3;                 ///< IMU seed error [m] (exact magnitude, random direction)
  double imu_rotation = 0.5e-3;                 ///< [rad]
  double stress_position = 0.25;                ///< +- range per axis for stroke-edge poses [m]
  double stress_rotation = 0.5235987755982988;  ///< +- roll/pitch/yaw range for them [rad] (30 deg)
  /// Stroke-edge poses have some strut within this fraction of the stroke of a limit.
  double stress_edge_fraction = 0.02;
  /// Near-singular poses have a scaled-Jacobian singular-value ratio log-uniform in this range.
  double stress_ratio_min = 1e-6;
  double stress_ratio_max = 1e-3;
  bool isValid(std::string* why) const;
};

enum class CaseKind { Workspace, StrokeEdge, NearSingular };
inline constexpr EnumName<CaseKind> kCaseKindNames[] = {
    {CaseKind::Workspace, "workspace"},
    {CaseKind::StrokeEdge, "stroke_edge"},
    {CaseKind::NearSingular, "near_singular"},
};
HEXAPOSE_ENUM_TABLE(CaseKind, kCaseKindNames, NearSingular);

struct BenchCase {
  Pose T_b_p_true;
  StrutLengths lengths;  ///< inverseKinematics(T_b_p_true) [m]
  Pose T_b_p_seed;
  CaseKind kind = CaseKind::Workspace;
  double singular_value_ratio = 1.0;  ///< of the scaled Jacobian at the true pose
};

/// The cases of one scenario. Deterministic in (geometry, scenario, options). Stress asks for
/// hard poses and may return fewer than options.poses when the geometry has few of them.
std::vector<BenchCase> makeScenario(const Geometry& geometry, Scenario scenario, const ScenarioOptions& options);

/// How one solve ended, judged against the truth and the lengths (never on the claim alone).
enum class Outcome {
  Success,          ///< claimed converged, pose within tolerance of the truth, lengths reproduced
  ReportedFailure,  ///< the solver returned a status other than Converged
  Inaccurate,       ///< claimed converged, lengths reproduced, pose within inaccurate_bound of
                    ///< the truth but not within the success tolerance (ill-conditioned: near a
                    ///< singularity the lengths fit and the pose is still off)
  OtherSolution,    ///< claimed converged, lengths reproduced, pose farther from the truth than
                    ///< inaccurate_bound (another assembly mode)
  SilentFailure,    ///< claimed converged, but the pose does not reproduce the lengths
};
inline constexpr EnumName<Outcome> kOutcomeNames[] = {
    {Outcome::Success, "success"},
    {Outcome::ReportedFailure, "reported_failure"},
    {Outcome::Inaccurate, "inaccurate"},
    {Outcome::OtherSolution, "other_solution"},
    {Outcome::SilentFailure, "silent_failure"},
};
HEXAPOSE_ENUM_TABLE(Outcome, kOutcomeNames, SilentFailure);

struct BenchOptions {
  int rounds = 5;                  ///< timed passes over all cases (after one untimed pass)
  double success_position = 1e-9;  ///< [m]
  double success_rotation = 1e-9;  ///< [rad]
  double length_tolerance = 1e-9;  ///< a pose reproduces the lengths when max_k |l_k - l| <= this [m]
  double inaccurate_bound = 1e-6;  ///< Inaccurate vs OtherSolution [m] and [rad]
  /// Heap allocations so far in the process (the fk-bench executable installs a counting
  /// allocator); nullptr when allocations are not counted.
  std::uint64_t (*allocation_count)() = nullptr;
  int max_examples = 5;  ///< failure examples kept per solver and scenario
  bool isValid(std::string* why) const;
};

struct FailureExample {
  int case_index = 0;
  CaseKind kind = CaseKind::Workspace;
  Outcome outcome = Outcome::Success;
  SolveStatus status = SolveStatus::Failed;
  const char* detail = "";
  double position_error_m = 0.0;
  double rotation_error_rad = 0.0;
  double length_residual_m = 0.0;
};

struct StatusCount {
  std::string detail;  ///< solver-native status
  int count = 0;
};

struct BenchResult {
  std::string solver;
  std::string scenario;
  int solves = 0;  ///< cases (each timed `rounds` times)
  double median_us = 0.0;
  double p99_us = 0.0;
  double mean_iterations = 0.0;
  int max_iterations = 0;
  double success_rate = 0.0;  ///< fraction of cases with Outcome::Success
  int reported_failures = 0;
  int inaccurate = 0;
  int other_solutions = 0;
  int silent_failures = 0;
  std::vector<StatusCount> failure_statuses;  ///< native statuses of the non-successes
  double worst_position_error_m = 0.0;        ///< over all cases (inf if a pose is non-finite)
  double worst_rotation_error_rad = 0.0;
  double worst_length_residual_m = 0.0;
  std::optional<double> allocations_per_solve;  ///< empty when not counted
  std::optional<double> ratio_to_hexapose;      ///< median / hexapose's median, same run
  std::vector<FailureExample> examples;
};

/// Runs each solver (all built for `geometry`) on every case: one untimed pass (accuracy, outcome, allocations), then
/// `rounds` timed passes, solvers interleaved within each pass. A time sample is one solve
/// between two steady_clock reads minus the measured clock overhead; median and p99 are over
/// all samples (cases x rounds).
std::vector<BenchResult> runBench(const Geometry& geometry, std::span<FkSolver* const> solvers, Scenario scenario,
                                  std::span<const BenchCase> cases, const BenchOptions& options);

/// Median cost of one steady_clock::now() pair [ns] (what runBench subtracts).
double clockOverheadNs();

/// The all-assembly-modes figure of fk-bench: modes found and wall time for the lengths of
/// `T_b_p` (median of `repeats` runs), and whether T_b_p itself is among them.
struct ModesBenchResult {
  int modes = 0;
  double median_ms = 0.0;
  int starts = 0;
  bool found_reference = false;
};
ModesBenchResult benchAssemblyModes(const Geometry& geometry, const Pose& T_b_p, const AssemblyModeOptions& options,
                                    int repeats);

}  // namespace hexapose::fk_peers
