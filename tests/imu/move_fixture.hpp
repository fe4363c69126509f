#pragma once
// A rest-to-rest test move for the 1-D chain: 0.5 s rest, a 100 mm minimum-jerk move of
// 1.2 s, 0.8 s rest, sampled at 1 kHz, with exact a, v, x.
#include <cmath>
#include <vector>

namespace hexapose::imu::testing {

struct Move {
  std::vector<double> t, a, v, x;
  double t_start = 0.5, t_end = 1.7;
};

inline Move minimumJerkMove(double distance = 0.1, double rate = 1000.0, double rest_before = 0.5,
                            double duration = 1.2, double rest_after = 0.8) {
  Move m;
  m.t_start = rest_before;
  m.t_end = rest_before + duration;
  const int n = static_cast<int>(std::round((rest_before + duration + rest_after) * rate)) + 1;
  for (int k = 0; k < n; ++k) {
    const double t = k / rate;
    const double s = std::clamp((t - rest_before) / duration, 0.0, 1.0);
    const bool moving = t > rest_before && t < rest_before + duration;
    m.t.push_back(t);
    m.x.push_back(distance * (10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s));
    m.v.push_back(moving ? distance / duration * (30 * s * s - 60 * s * s * s + 30 * s * s * s * s) : 0.0);
    m.a.push_back(moving ? distance / (duration * duration) * (60 * s - 180 * s * s + 120 * s * s * s) : 0.0);
  }
  return m;
}

inline double rms(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (size_t k = 0; k < a.size(); ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
  return std::sqrt(s / static_cast<double>(a.size()));
}

}  // namespace hexapose::imu::testing
