#pragma once
/// All assembly modes: every real platform pose T_b_p with l(T_b_p) = lengths. A general
/// Gough-Stewart platform has up to 40 of them (the forward kinematics is a degree-40
/// polynomial system; Dietmaier 1998 exhibited 40 real ones).
///
/// Method: multi-start Newton with de-duplication, where only the attitude is sampled.
/// For a fixed attitude R the six sphere equations |p + c_k|^2 = l_k^2, c_k = R P_k - B_k,
/// differ pairwise by equations *linear* in p:
///   2 p . (c_k - c_1) = l_k^2 - l_1^2 - |c_k|^2 + |c_1|^2,  k = 2..6,
/// so each sampled R (uniform on SO(3)) gets the least-squares position that best fits the
/// lengths (and, when those equations lose rank, e.g. for a planar platform parallel to a
/// planar base, both roots along the lost direction). Each seed is refined by
/// forwardKinematics; converged poses closer than the de-duplication tolerances to a known
/// mode are dropped. Sampling a 3-dimensional space instead of six makes a few thousand starts
/// enough; `last_new_start` shows how early the last mode appeared (a completeness hint: the
/// method finds real solutions only and cannot prove none is missing).
#include <cstdint>
#include <string>
#include <vector>

#include "hexapose/kinematics/forward.hpp"

namespace hexapose {

struct AssemblyModeOptions {
  /// Sampled attitudes (each gives one or two seeds). On both shipped geometries every mode
  /// appears within the first 400 starts for each of several random seeds; 2000 is the margin.
  int starts = 2000;
  std::uint64_t seed = 1;              ///< random seed: the result is a pure function of the inputs
  double distinct_position = 1e-6;     ///< two modes are the same when closer than this [m] ...
  double distinct_rotation = 1e-6;     ///< ... and this [rad]
  FkOptions newton = defaultNewton();  ///< Newton options for each start
  bool isValid(std::string* why) const;

  static FkOptions defaultNewton() {
    FkOptions o;
    o.max_iterations = 40;
    return o;
  }
};

struct AssemblyMode {
  Pose T_b_p;
  /// Converged, or Singular when the lengths fit but the Jacobian is singular there.
  FkStatus status = FkStatus::Converged;
  double residual = 0.0;  ///< max_k |l_k(T_b_p) - l_k| [m]
  double rcond = 0.0;     ///< reciprocal 1-norm condition estimate of the FK Jacobian (FkSummary)
  /// sigma_min / sigma_max of d_lengths_d_pose with rotation columns divided by the largest
  /// platform-joint radius: unit-free conditioning, 0 at a singularity.
  double singular_value_ratio = 0.0;
};

struct AssemblyModes {
  /// Distinct modes, ordered by distance from the geometry's home pose (nearest first).
  std::vector<AssemblyMode> modes;
  int starts = 0;            ///< Newton starts run
  int converged_starts = 0;  ///< starts that converged (to a new mode or a known one)
  int last_new_start = -1;   ///< index of the start that found the last new mode
};

/// Enumerates the real assembly modes for `lengths` [m]. Not for the control loop (allocates).
AssemblyModes allAssemblyModes(const Geometry& geometry, const StrutLengths& lengths,
                               const AssemblyModeOptions& options = {});

}  // namespace hexapose
