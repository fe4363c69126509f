#include "hexapose/imu/integrate.hpp"

#include <cmath>
#include <cstring>

namespace hexapose::imu {

SeriesCheck validateSeries(std::span<const double> t, std::span<const double> y, std::size_t min_samples) noexcept {
  if (!y.empty() && y.size() != t.size()) return {SeriesStatus::SizeMismatch, 0};
  if (t.size() < min_samples) return {SeriesStatus::TooShort, t.size()};
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!std::isfinite(t[k])) return {SeriesStatus::NonFinite, k};
    if (k > 0 && !(t[k] > t[k - 1])) return {SeriesStatus::NonMonotonicTime, k};
  }
  for (std::size_t k = 0; k < y.size(); ++k) {
    if (!std::isfinite(y[k])) return {SeriesStatus::NonFinite, k};
  }
  return {};
}

std::size_t minimumSamples(IntegrationRule rule) { return rule == IntegrationRule::Simpson ? 3 : 2; }

namespace {

// Integrals of the parabola through (0, f0), (h0, f1), (h0 + h1, f2):
//   over [0, h0]:        f0 h0 + d1 h0^2 / 2 - c h0^3 / 6
//   over [0, h0 + h1]:   (h0 + h1)/6 [(2 - h1/h0) f0 + (h0 + h1)^2/(h0 h1) f1 + (2 - h0/h1) f2]
// with d1 = (f1 - f0)/h0 and c = ((f2 - f1)/h1 - d1)/(h0 + h1) (the Newton form
// p(s) = f0 + d1 s + c s (s - h0)). Equal steps give h/12 (5 f0 + 8 f1 - f2) and Simpson's h/3 (f0 + 4 f1 + f2).
double parabolaFirstStep(double h0, double h1, double f0, double f1, double f2) {
  const double d1 = (f1 - f0) / h0;
  const double c = ((f2 - f1) / h1 - d1) / (h0 + h1);
  return f0 * h0 + 0.5 * d1 * h0 * h0 - c * h0 * h0 * h0 / 6.0;
}
double parabolaPair(double h0, double h1, double f0, double f1, double f2) {
  const double H = h0 + h1;
  return H / 6.0 * ((2.0 - h1 / h0) * f0 + H * H / (h0 * h1) * f1 + (2.0 - h0 / h1) * f2);
}

template <typename Step>
void integrateWith(IntegrationRule rule, Step h, std::span<const double> f, double initial, std::span<double> out) {
  const std::size_t n = f.size();
  switch (rule) {
    case IntegrationRule::Rectangle: {
      double prev = f[0];
      out[0] = initial;
      for (std::size_t k = 1; k < n; ++k) {
        const double fk = f[k];
        out[k] = out[k - 1] + h(k) * prev;
        prev = fk;
      }
      return;
    }
    case IntegrationRule::Trapezoid: {
      double prev = f[0];
      out[0] = initial;
      for (std::size_t k = 1; k < n; ++k) {
        const double fk = f[k];
        out[k] = out[k - 1] + 0.5 * h(k) * (prev + fk);
        prev = fk;
      }
      return;
    }
    case IntegrationRule::Simpson: {
      out[0] = initial;
      // Even samples: composite Simpson over pairs. Odd samples: branch off the even chain.
      for (std::size_t k = 2; k < n; k += 2) {
        out[k] = out[k - 2] + parabolaPair(h(k - 1), h(k), f[k - 2], f[k - 1], f[k]);
      }
      for (std::size_t k = 1; k < n; k += 2) {
        if (k + 1 < n) {
          out[k] = out[k - 1] + parabolaFirstStep(h(k), h(k + 1), f[k - 1], f[k], f[k + 1]);
        } else {
          // Last sample at an odd index: the last step [t_{k-1}, t_k] of the parabola through k-2, k-1, k.
          const double pair = parabolaPair(h(k - 1), h(k), f[k - 2], f[k - 1], f[k]);
          const double first = parabolaFirstStep(h(k - 1), h(k), f[k - 2], f[k - 1], f[k]);
          out[k] = out[k - 1] + (pair - first);
        }
      }
      return;
    }
  }
}

SeriesCheck checkValues(std::span<const double> f, double initial) {
  for (std::size_t k = 0; k < f.size(); ++k) {
    if (!std::isfinite(f[k])) return {SeriesStatus::NonFinite, k};
  }
  if (!std::isfinite(initial)) return {SeriesStatus::NonFinite, 0};
  return {};
}

}  // namespace

SeriesCheck integrateCumulative(IntegrationRule rule, std::span<const double> t, std::span<const double> f,
                                double initial, std::span<double> out) noexcept {
  if (out.size() != f.size()) return {SeriesStatus::SizeMismatch, 0};
  SeriesCheck check = validateSeries(t, f, minimumSamples(rule));
  if (!check.ok()) return check;
  check = checkValues(f, initial);
  if (!check.ok()) return check;
  integrateWith(
      rule, [&](std::size_t k) { return t[k] - t[k - 1]; }, f, initial, out);
  return {};
}

SeriesCheck integrateCumulative(IntegrationRule rule, double dt, std::span<const double> f, double initial,
                                std::span<double> out) noexcept {
  if (out.size() != f.size()) return {SeriesStatus::SizeMismatch, 0};
  if (!(dt > 0.0) || !std::isfinite(dt)) return {SeriesStatus::NonMonotonicTime, 0};
  if (f.size() < minimumSamples(rule)) return {SeriesStatus::TooShort, f.size()};
  const SeriesCheck check = checkValues(f, initial);
  if (!check.ok()) return check;
  integrateWith(
      rule, [dt](std::size_t) { return dt; }, f, initial, out);
  return {};
}

}  // namespace hexapose::imu
