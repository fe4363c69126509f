#include "hexapose/imu/bias_model.hpp"

#include <cmath>

namespace hexapose::imu {

double BiasModel::evaluate(double t) const { return c0 + c1 * std::exp(-(t - t0) / time_constant); }

bool BiasFitOptions::isValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(function_tolerance > 0.0) || !(parameter_tolerance > 0.0)) return fail("tolerances must be > 0");
  if (!(min_time_constant_factor > 0.0) || !(max_time_constant_factor > min_time_constant_factor))
    return fail("need 0 < min_time_constant_factor < max_time_constant_factor");
  if (start_grid < 2) return fail("start_grid must be >= 2");
  return true;
}

ResidualStats residualStatistics(std::span<const double> e) noexcept {
  ResidualStats s;
  const std::size_t n = e.size();
  if (n < 3) return s;
  double sum = 0.0, sum2 = 0.0;
  for (double v : e) {
    if (!std::isfinite(v)) return s;
    sum += v;
    sum2 += v * v;
  }
  s.count = n;
  s.mean = sum / static_cast<double>(n);
  s.rms = std::sqrt(sum2 / static_cast<double>(n));
  double c0 = 0.0, c1 = 0.0, c2 = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double d = e[k] - s.mean;
    c0 += d * d;
    if (k >= 1) c1 += d * (e[k - 1] - s.mean);
    if (k >= 2) c2 += d * (e[k - 2] - s.mean);
  }
  s.std_dev = std::sqrt(c0 / static_cast<double>(n - 1));
  s.autocorr_lag1 = c0 > 0.0 ? c1 / c0 : 0.0;
  s.autocorr_lag2 = c0 > 0.0 ? c2 / c0 : 0.0;
  return s;
}

}  // namespace hexapose::imu
