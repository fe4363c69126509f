#include "hexapose/sim/profile.hpp"

#include <algorithm>
#include <cmath>

#include "hexapose/core/ensure.hpp"

namespace hexapose::sim {

bool ProfileSpec::isValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (shape == ProfileShape::Quintic) {
    if (!(duration > 0.0) || !std::isfinite(duration)) return fail("profile duration must be > 0 s");
  } else {
    if (!(v_max > 0.0 && a_max > 0.0 && j_max > 0.0) || !std::isfinite(v_max + a_max + j_max)) {
      return fail("jerk-limited profile needs v_max, a_max, j_max > 0");
    }
  }
  return true;
}

Profile::Profile(double distance, const ProfileSpec& spec) : shape_(spec.shape), distance_(distance) {
  HEXAPOSE_ENSURE_VALID(spec);
  if (shape_ == ProfileShape::Quintic) {
    duration_ = distance > 0.0 ? spec.duration : 0.0;
    v_peak_ = 1.875 * distance / spec.duration;
    return;
  }
  if (!(distance > 0.0)) return;
  // Peak acceleration a and peak velocity V of the symmetric S-curve.
  const double j = spec.j_max;
  double a = std::min(spec.a_max, std::sqrt(spec.v_max * j));
  double V = spec.v_max;
  // Distance of the accel + decel phases at peak velocity V with peak acceleration a:
  // each phase lasts V/a + a/j, so together they cover V (V/a + a/j).
  if (V * (V / a + a / j) > distance) {
    // v_max is not reached: V from V^2/a + V a/j = D, if the constant-a piece survives.
    V = 0.5 * a * (-a / j + std::sqrt(a * a / (j * j) + 4.0 * distance / a));
    if (V < a * a / j) {  // no constant-acceleration piece: triangular acceleration
      V = std::cbrt(distance * distance * j / 4.0);
      a = std::sqrt(V * j);
    }
  }
  const double tj = a / j;
  const double ta = std::max(V / a - tj, 0.0);
  const double tv = std::max((distance - V * (V / a + a / j)) / V, 0.0);
  const double durations[7] = {tj, ta, tj, tv, tj, ta, tj};
  const double jerks[7] = {j, 0.0, -j, 0.0, -j, 0.0, j};
  ProfileState s;
  double t = 0.0;
  for (int k = 0; k < 7; ++k) {
    t0_[k] = t;
    jerk_[k] = jerks[k];
    start_[k] = s;
    const double d = durations[k];
    s.x += s.v * d + 0.5 * s.a * d * d + jerks[k] * d * d * d / 6.0;
    s.v += s.a * d + 0.5 * jerks[k] * d * d;
    s.a += jerks[k] * d;
    t += d;
  }
  t0_[7] = t;
  duration_ = t;
  v_peak_ = V;
}

ProfileState Profile::at(double t) const {
  ProfileState out;
  if (t <= 0.0 || duration_ <= 0.0) return out;
  if (t >= duration_) {
    out.x = distance_;
    return out;
  }
  if (shape_ == ProfileShape::Quintic) {
    const double T = duration_, s = t / T;
    const double s2 = s * s, s3 = s2 * s;
    out.x = distance_ * (10.0 * s3 - 15.0 * s3 * s + 6.0 * s3 * s2);
    out.v = distance_ / T * (30.0 * s2 - 60.0 * s3 + 30.0 * s3 * s);
    out.a = distance_ / (T * T) * (60.0 * s - 180.0 * s2 + 120.0 * s3);
    return out;
  }
  int k = 6;
  while (k > 0 && t < t0_[k]) --k;
  const double d = t - t0_[k];
  const ProfileState& s = start_[k];
  out.x = s.x + s.v * d + 0.5 * s.a * d * d + jerk_[k] * d * d * d / 6.0;
  out.v = s.v + s.a * d + 0.5 * jerk_[k] * d * d;
  out.a = s.a + jerk_[k] * d;
  return out;
}

}  // namespace hexapose::sim
