#pragma once
/// Rest-to-rest 1-D motion profiles for point-to-point moves: x goes from 0 to `distance`
/// [m] (or any unit), starting and ending at rest (v = a = 0).
///   Quintic:      x(t) = D (10 s^3 - 15 s^4 + 6 s^5), s = t / duration (minimum jerk).
///   JerkLimited:  the time-optimal 7-segment S-curve under |v| <= v_max, |a| <= a_max,
///                 |j| <= j_max (constant-jerk pieces; a cruise segment only if v_max is
///                 reached). Acceleration is continuous, jerk is piecewise constant.
#include <array>
#include <string>

#include "hexapose/core/enum_table.hpp"

namespace hexapose::sim {

enum class ProfileShape { Quintic, JerkLimited };
/// `jerk-limited` is the spelling before the one vocabulary; files with it still read.
inline constexpr EnumName<ProfileShape> kProfileShapeNames[] = {
    {ProfileShape::Quintic, "quintic"},
    {ProfileShape::JerkLimited, "jerk_limited", "jerk-limited"},
};
HEXAPOSE_ENUM_TABLE(ProfileShape, kProfileShapeNames, JerkLimited);

/// What a scenario says about a move's profile.
struct ProfileSpec {
  ProfileShape shape = ProfileShape::JerkLimited;
  double duration = 1.0;  ///< quintic: move time [s]
  double v_max = 0.25;    ///< jerk-limited limits [m/s, m/s^2, m/s^3]
  double a_max = 5.0;
  double j_max = 250.0;
  bool isValid(std::string* why) const;
};

struct ProfileState {
  double x = 0.0, v = 0.0, a = 0.0;
};

class Profile {
 public:
  Profile() = default;
  /// Precondition: spec.isValid(), distance >= 0.
  Profile(double distance, const ProfileSpec& spec);
  double duration() const { return duration_; }
  double distance() const { return distance_; }
  /// State at time t [s] after the start; at rest at 0 before and at `distance` after.
  ProfileState at(double t) const;
  /// Largest |v| over the move.
  double peakVelocity() const { return v_peak_; }

 private:
  ProfileShape shape_ = ProfileShape::Quintic;
  double distance_ = 0.0, duration_ = 0.0, v_peak_ = 0.0;
  // Jerk-limited: up to 7 pieces of constant jerk.
  std::array<double, 8> t0_{};  // start times; t0_[7] = duration
  std::array<double, 7> jerk_{};
  std::array<ProfileState, 7> start_{};
};

}  // namespace hexapose::sim
