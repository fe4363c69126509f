#pragma once
/// Excitation design for commissioning (issue 9): a jerk-limited multi-axis sequence of TCP
/// moves that a hexapod runs while IMU and encoders are recorded, built so that one batch
/// identification sees every parameter of the machine model (fusion/machine_model.hpp):
///  - every one of the six axes (x, y, z of b; roll, pitch, yaw of the TCP) gets doublets
///    home -> +A -> -A -> home, so every strut reverses several times (backlash);
///  - the doublets repeat at several acceleration levels (compliance scales with the
///    acceleration, an IMU scale factor with the specific force: levels separate them);
///  - diagonal moves combine all six axes (cross-axis misalignment, the CoM's coupling);
///  - rests at home between the level blocks (biases, the static sag).
/// Translations use the jerk-limited S-curve (profile.hpp) with a_max = the level; pure
/// rotations the quintic, timed so its peak angular acceleration is level / lever_arm and its
/// peak angular jerk at most j_max / lever_arm. Blocks repeat, cycling through the levels,
/// while they fit the duration; the last rest takes what is left, so the moves last exactly
/// `duration`. Every commanded strut is checked against the stroke and the actuator limits
/// (sampled at 1 ms).
#include <array>
#include <string>
#include <vector>

#include "hexapose/core/enum_table.hpp"
#include "hexapose/kinematics/geometry.hpp"
#include "hexapose/sim/hexapod.hpp"

namespace hexapose::sim {

struct ExcitationOptions {
  double duration = 59.0;                                     ///< total of the moves and dwells [s]
  double translation_amplitude = 0.03;                        ///< A along x, y, z of b [m]
  double rotation_amplitude = 0.052;                          ///< A about roll, pitch, yaw [rad] (3 deg)
  std::vector<double> acceleration_levels = {1.0, 3.0, 6.0};  ///< TCP a_max per block [m/s^2]
  double v_max = 0.2;                                         ///< TCP speed limit [m/s]
  double j_max = 100.0;                                       ///< TCP jerk limit [m/s^3]
  double lever_arm = 0.3;                ///< rotation levels = level / lever_arm [rad/s^2 per m/s^2] [m]
  double dwell = 0.15;                   ///< pause after each stroke [s]
  double rest = 1.5;                     ///< rest at home after each block [s]
  double strut_speed_max = 0.3;          ///< actuator limit [m/s]
  double strut_acceleration_max = 20.0;  ///< actuator limit [m/s^2]
  int min_reversals = 4;                 ///< every strut must reverse at least this often
  bool isValid(std::string* why) const;
};

enum class ExcitationStatus {
  Ok,
  InvalidOptions,   ///< an option out of range (why says which)
  InvalidGeometry,  ///< the geometry itself is invalid
  TooShort,         ///< one block per level does not fit the duration
  OutsideStroke,    ///< a commanded strut leaves the stroke
  ActuatorLimit,    ///< a commanded strut exceeds the speed or acceleration limit
  TooFewReversals,  ///< a strut reverses fewer than min_reversals times
};
inline constexpr EnumName<ExcitationStatus> kExcitationStatusNames[] = {
    {ExcitationStatus::Ok, "ok"},
    {ExcitationStatus::InvalidOptions, "invalid_options"},
    {ExcitationStatus::InvalidGeometry, "invalid_geometry"},
    {ExcitationStatus::TooShort, "too_short"},
    {ExcitationStatus::OutsideStroke, "outside_stroke"},
    {ExcitationStatus::ActuatorLimit, "actuator_limit"},
    {ExcitationStatus::TooFewReversals, "too_few_reversals"},
};
HEXAPOSE_ENUM_TABLE(ExcitationStatus, kExcitationStatusNames, TooFewReversals);
using ::hexapose::toString;

/// What the designed sequence does to the machine (from the commanded trajectory).
struct ExcitationStats {
  std::array<int, 6> strut_reversals{};                   ///< sign changes of each strut's commanded velocity
  int rests = 0;                                          ///< rests at home of at least options.rest
  int blocks = 0;                                         ///< level blocks
  Vec6 peak_twist = Vec6::Zero();                         ///< peak |v| of the TCP per axis of b [m/s], |w| [rad/s]
  double peak_strut_speed = 0.0;                          ///< [m/s]
  double peak_strut_acceleration = 0.0;                   ///< [m/s^2]
  double min_strut_length = 0.0, max_strut_length = 0.0;  ///< [m]
};

struct ExcitationResult {
  ExcitationStatus status = ExcitationStatus::Ok;
  std::string why;  ///< empty when Ok
  std::vector<TcpMove> moves;
  ExcitationStats stats;
  bool ok() const { return status == ExcitationStatus::Ok; }
};

/// Designs the excitation for `geometry` starting and ending at its home TCP pose.
ExcitationResult designExcitation(const Geometry& geometry, const ExcitationOptions& options);

/// The statistics above for any move list (from the home TCP pose, no rest before), sampled
/// every `dt` [s]; `rest_min` [s] is the shortest pause at home counted as a rest.
ExcitationStats excitationStats(const Geometry& geometry, const std::vector<TcpMove>& moves, double rest_min,
                                double dt = 1e-3);

}  // namespace hexapose::sim
