#include "hexapose/sim/excitation.hpp"

#include <algorithm>
#include <cmath>

#include "hexapose/kinematics/inverse.hpp"

namespace hexapose::sim {
namespace {

// Quintic x = D (10 s^3 - 15 s^4 + 6 s^5): peak |a| = (10 / sqrt 3) D / T^2, peak |j| = 60 D / T^3.
constexpr double kQuinticPeakAccel = 5.773502691896258;
constexpr double kQuinticPeakJerk = 60.0;

HexapodScenario scenarioOf(const Geometry& geometry, const std::vector<TcpMove>& moves) {
  HexapodScenario s;
  s.geometry = geometry;
  s.rest_before = 0.0;
  s.moves = moves;
  return s;
}

double durationOf(const Geometry& geometry, const std::vector<TcpMove>& moves) {
  return CommandedTrajectory(scenarioOf(geometry, moves)).duration();
}

class Designer {
 public:
  Designer(const Geometry& g, const ExcitationOptions& o) : o_(o) {
    const Pose home = g.T_b_p_home * Pose{Mat3::Identity(), g.p_p_tcp};
    home_p_ = home.p;
    home_rpy_ = rpyFromRotation(home.R);
    from_ = home;
  }

  /// One block at acceleration level a [m/s^2]: doublets on the six axes, two diagonal
  /// doublets over all axes, back home, rest.
  void block(double a, std::vector<TcpMove>* moves) {
    for (int axis = 0; axis < 6; ++axis) {
      Vec6 e = Vec6::Zero();
      e[axis] = axis < 3 ? o_.translation_amplitude : o_.rotation_amplitude;
      moves->push_back(to(e, a, o_.dwell));
      moves->push_back(to(-e, a, o_.dwell));
      moves->push_back(to(Vec6::Zero(), a, o_.dwell));
    }
    Vec6 d1, d2;
    d1 << 1, -1, 1, -1, 1, -1;
    d2 << 1, 1, -1, 1, -1, -1;
    for (const Vec6& d : {d1, d2}) {
      Vec6 e;
      e << 0.7 * o_.translation_amplitude * d.head<3>(), 0.7 * o_.rotation_amplitude * d.tail<3>();
      moves->push_back(to(e, a, o_.dwell));
      moves->push_back(to(-e, a, o_.dwell));
    }
    moves->push_back(to(Vec6::Zero(), a, o_.rest));
  }

 private:
  TcpMove to(const Vec6& offset, double a, double dwell) {
    TcpMove m;
    m.position = home_p_ + offset.head<3>();
    m.rpy = home_rpy_ + offset.tail<3>();
    m.dwell = dwell;
    const Pose target{rotationFromRpy(m.rpy), m.position};
    if ((target.p - from_.p).norm() > 1e-12) {
      m.profile = {ProfileShape::JerkLimited, 1.0, o_.v_max, a, o_.j_max};
    } else {
      const double angle = std::max(logSO3(from_.R.transpose() * target.R).norm(), 1e-9);
      const double alpha = a / o_.lever_arm, jerk = o_.j_max / o_.lever_arm;
      const double T =
          std::max(std::sqrt(kQuinticPeakAccel * angle / alpha), std::cbrt(kQuinticPeakJerk * angle / jerk));
      m.profile = {ProfileShape::Quintic, T, o_.v_max, a, o_.j_max};
    }
    from_ = target;
    return m;
  }

  const ExcitationOptions& o_;
  Vec3 home_p_, home_rpy_;
  Pose from_;
};

}  // namespace

bool ExcitationOptions::isValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(duration > 0.0) || !std::isfinite(duration)) return fail("duration must be > 0 s");
  if (!(translation_amplitude > 0.0 && rotation_amplitude > 0.0 && rotation_amplitude < 0.5)) {
    return fail("amplitudes must be > 0 (rotation below 0.5 rad)");
  }
  if (acceleration_levels.empty()) return fail("give at least one acceleration level");
  for (double a : acceleration_levels) {
    if (!(a > 0.0) || !std::isfinite(a)) return fail("acceleration levels must be > 0 m/s^2");
  }
  if (!(v_max > 0.0 && j_max > 0.0 && lever_arm > 0.0)) return fail("v_max, j_max and lever_arm must be > 0");
  if (!(dwell >= 0.0 && rest > 0.0)) return fail("dwell must be >= 0 s and rest > 0 s");
  if (!(strut_speed_max > 0.0 && strut_acceleration_max > 0.0)) return fail("actuator limits must be > 0");
  if (min_reversals < 0) return fail("min_reversals must be >= 0");
  return true;
}

ExcitationStats excitationStats(const Geometry& geometry, const std::vector<TcpMove>& moves, double rest_min,
                                double dt) {
  const HexapodScenario s = scenarioOf(geometry, moves);
  const CommandedTrajectory traj(s);
  ExcitationStats st;
  st.min_strut_length = 1e9;
  st.max_strut_length = -1e9;
  std::array<int, 6> sign{};
  StrutLengths dl_prev = StrutLengths::Zero();
  double rest_start = -1.0;
  bool rest_counted = false;
  const size_t n = static_cast<size_t>(std::floor(traj.duration() / dt + 1e-9)) + 1;
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    Vec6 xi_dot;
    const Pose T = traj.platformPose(t, &xi_dot);
    Mat66 J;
    const StrutLengths l = inverseKinematics(geometry, T, nullptr, &J);
    const StrutLengths dl = J * xi_dot;
    st.min_strut_length = std::min(st.min_strut_length, l.minCoeff());
    st.max_strut_length = std::max(st.max_strut_length, l.maxCoeff());
    st.peak_strut_speed = std::max(st.peak_strut_speed, dl.cwiseAbs().maxCoeff());
    if (i > 0)
      st.peak_strut_acceleration = std::max(st.peak_strut_acceleration, ((dl - dl_prev) / dt).cwiseAbs().maxCoeff());
    dl_prev = dl;
    for (int k = 0; k < 6; ++k) {
      if (std::abs(dl[k]) < 1e-4) continue;  // [m/s]: a reversal is a real change of direction
      const int sk = dl[k] > 0.0 ? 1 : -1;
      if (sign[k] != 0 && sk != sign[k]) ++st.strut_reversals[k];
      sign[k] = sk;
    }
    Vec6 twist_b;
    twist_b << T.R * (xi_dot.head<3>() + xi_dot.tail<3>().cross(geometry.p_p_tcp)), T.R * xi_dot.tail<3>();
    st.peak_twist = st.peak_twist.cwiseMax(twist_b.cwiseAbs());
    const bool at_home = xi_dot.norm() < 1e-12 && poseError(geometry.T_b_p_home, T).norm() < 1e-9;
    if (at_home) {
      if (rest_start < 0.0) rest_start = t, rest_counted = false;
      if (!rest_counted && t - rest_start >= rest_min - dt - 1e-9) ++st.rests, rest_counted = true;
    } else {
      rest_start = -1.0;
    }
  }
  return st;
}

ExcitationResult designExcitation(const Geometry& geometry, const ExcitationOptions& o) {
  ExcitationResult r;
  auto fail = [&](ExcitationStatus status, const std::string& why) {
    r.status = status;
    r.why = why;
    return r;
  };
  std::string why;
  if (!o.isValid(&why)) return fail(ExcitationStatus::InvalidOptions, why);
  if (!isValid(geometry, &why)) return fail(ExcitationStatus::InvalidGeometry, why);
  Designer designer(geometry, o);
  const size_t levels = o.acceleration_levels.size();
  for (size_t i = 0; i < levels; ++i) designer.block(o.acceleration_levels[i], &r.moves);
  double total = durationOf(geometry, r.moves);
  if (total > o.duration) {
    return fail(ExcitationStatus::TooShort, "one block per acceleration level needs " + std::to_string(total) +
                                                " s, more than the duration " + std::to_string(o.duration) + " s");
  }
  int blocks = static_cast<int>(levels);
  for (size_t i = 0;; ++i) {  // more blocks, cycling through the levels, while they fit
    std::vector<TcpMove> more = r.moves;
    designer.block(o.acceleration_levels[i % levels], &more);  // a block starts and ends at home
    const double t = durationOf(geometry, more);
    if (t > o.duration) break;
    r.moves.swap(more);
    total = t;
    ++blocks;
  }
  r.moves.back().dwell += o.duration - total;
  r.stats = excitationStats(geometry, r.moves, o.rest);
  r.stats.blocks = blocks;
  const ExcitationStats& st = r.stats;
  if (st.min_strut_length < geometry.strut_min || st.max_strut_length > geometry.strut_max) {
    return fail(ExcitationStatus::OutsideStroke, "the struts span [" + std::to_string(st.min_strut_length) + ", " +
                                                     std::to_string(st.max_strut_length) + "] m, outside the stroke [" +
                                                     std::to_string(geometry.strut_min) + ", " +
                                                     std::to_string(geometry.strut_max) + "] m: lower the amplitudes");
  }
  if (st.peak_strut_speed > o.strut_speed_max || st.peak_strut_acceleration > o.strut_acceleration_max) {
    return fail(ExcitationStatus::ActuatorLimit,
                "peak strut speed " + std::to_string(st.peak_strut_speed) + " m/s and acceleration " +
                    std::to_string(st.peak_strut_acceleration) + " m/s^2 exceed the limits " +
                    std::to_string(o.strut_speed_max) + " m/s, " + std::to_string(o.strut_acceleration_max) +
                    " m/s^2: lower the levels or v_max");
  }
  for (int k = 0; k < 6; ++k) {
    if (st.strut_reversals[k] < o.min_reversals) {
      return fail(ExcitationStatus::TooFewReversals, "strut " + std::to_string(k + 1) + " reverses " +
                                                         std::to_string(st.strut_reversals[k]) + " times, fewer than " +
                                                         std::to_string(o.min_reversals));
    }
  }
  return r;
}

}  // namespace hexapose::sim
