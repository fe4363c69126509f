#include "hexapose/fusion/zero_phase.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hexapose::fusion {
namespace {

struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
  void run(std::vector<double>* y) const {
    // direct form II transposed, started at the steady state of a constant first sample x0
    // (a high-pass maps it to 0): y = b0 x0 + s1 = 0, s1 = b1 x0 + s2, s2 = b2 x0
    const double x0 = (*y)[0];
    double s1 = -b0 * x0;
    double s2 = -(b0 + b1) * x0;
    for (double& v : *y) {
      const double x = v;
      const double out = b0 * x + s1;
      s1 = b1 * x - a1 * out + s2;
      s2 = b2 * x - a2 * out;
      v = out;
    }
  }
};

Biquad highPass(double rate_hz, double cutoff_hz, double q) {
  const double k = std::tan(std::numbers::pi * cutoff_hz / rate_hz);
  const double norm = 1.0 / (1.0 + k / q + k * k);
  Biquad b;
  b.b0 = norm;
  b.b1 = -2.0 * norm;
  b.b2 = norm;
  b.a1 = 2.0 * (k * k - 1.0) * norm;
  b.a2 = (1.0 - k / q + k * k) * norm;
  return b;
}

}  // namespace

std::vector<double> zeroPhaseHighPass(std::span<const double> x, double rate_hz, double cutoff_hz) {
  const size_t n = x.size();
  if (n == 0) return {};
  const size_t pad = std::min<size_t>(n - 1, static_cast<size_t>(std::ceil(3.0 * rate_hz / cutoff_hz)));
  std::vector<double> y;
  y.reserve(n + 2 * pad);
  for (size_t i = pad; i >= 1; --i) y.push_back(2.0 * x[0] - x[i]);
  y.insert(y.end(), x.begin(), x.end());
  for (size_t i = 1; i <= pad; ++i) y.push_back(2.0 * x[n - 1] - x[n - 1 - i]);
  // 4th-order Butterworth: pole pairs at Q = 1 / (2 cos(pi/8)) and 1 / (2 cos(3 pi/8))
  const Biquad s1 = highPass(rate_hz, cutoff_hz, 1.0 / (2.0 * std::cos(std::numbers::pi / 8.0)));
  const Biquad s2 = highPass(rate_hz, cutoff_hz, 1.0 / (2.0 * std::cos(3.0 * std::numbers::pi / 8.0)));
  s1.run(&y);
  s2.run(&y);
  std::reverse(y.begin(), y.end());
  s1.run(&y);
  s2.run(&y);
  std::reverse(y.begin(), y.end());
  return std::vector<double>(y.begin() + static_cast<std::ptrdiff_t>(pad),
                             y.begin() + static_cast<std::ptrdiff_t>(pad + n));
}

}  // namespace hexapose::fusion
