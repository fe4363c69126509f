#pragma once
// Test helper: the frequency of the largest peak of a sampled signal's amplitude spectrum
// (a DFT scanned on a fine grid, i.e. a zero-padded FFT, with the mean removed).
#include <cmath>
#include <numbers>
#include <vector>

inline double dominantFrequency(const std::vector<double>& x, double rate_hz, double f_min, double f_max,
                                double step_hz = 0.05) {
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  double best_f = 0.0, best = -1.0;
  for (double f = f_min; f <= f_max; f += step_hz) {
    const double w = 2.0 * std::numbers::pi * f / rate_hz;
    double re = 0.0, im = 0.0;
    for (size_t k = 0; k < x.size(); ++k) {
      re += (x[k] - mean) * std::cos(w * static_cast<double>(k));
      im -= (x[k] - mean) * std::sin(w * static_cast<double>(k));
    }
    const double a = re * re + im * im;
    if (a > best) {
      best = a;
      best_f = f;
    }
  }
  return best_f;
}
