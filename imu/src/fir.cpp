#include "hexapose/imu/fir.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hexapose::imu {

bool FirDesignOptions::isValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) return fail("sample_rate_hz must be > 0");
  if (!(transition_hz > 0.0)) return fail("transition_hz must be > 0");
  if (!(cutoff_hz - 0.5 * transition_hz > 0.0)) return fail("cutoff_hz - transition_hz/2 must be > 0");
  if (!(cutoff_hz + 0.5 * transition_hz < 0.5 * sample_rate_hz))
    return fail("cutoff_hz + transition_hz/2 must be below the Nyquist frequency sample_rate_hz/2");
  if (!(stopband_attenuation_db > 0.0) || !(stopband_attenuation_db < 200.0))
    return fail("stopband_attenuation_db must be in (0, 200)");
  if (max_taps < 3) return fail("max_taps must be >= 3");
  return true;
}

namespace {

// Modified Bessel function of the first kind, order 0, by its power series (converges for
// all x; beta <= 20 needs well under 60 terms).
double besselI0(double x) {
  double sum = 1.0, term = 1.0;
  const double q = 0.25 * x * x;
  for (int k = 1; k < 200; ++k) {
    term *= q / (static_cast<double>(k) * k);
    sum += term;
    if (term < 1e-17 * sum) break;
  }
  return sum;
}

// Kaiser's empirical beta for attenuation A [dB].
double kaiserBeta(double A) {
  if (A > 50.0) return 0.1102 * (A - 8.7);
  if (A >= 21.0) return 0.5842 * std::pow(A - 21.0, 0.4) + 0.07886 * (A - 21.0);
  return 0.0;
}

void kaiserSinc(std::size_t n, double beta, double cutoff_normalised, std::vector<double>* taps) {
  taps->assign(n, 0.0);
  const double m = 0.5 * static_cast<double>(n - 1);
  const double i0b = besselI0(beta);
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double x = static_cast<double>(k) - m;
    const double ideal = x == 0.0 ? 2.0 * cutoff_normalised
                                  : std::sin(2.0 * std::numbers::pi * cutoff_normalised * x) / (std::numbers::pi * x);
    const double r = m > 0.0 ? x / m : 0.0;
    const double w = besselI0(beta * std::sqrt(std::max(0.0, 1.0 - r * r))) / i0b;
    (*taps)[k] = ideal * w;
    sum += (*taps)[k];
  }
  for (double& h : *taps) h /= sum;
}

}  // namespace

double firAmplitude(const FirFilter& filter, double frequency_hz) noexcept {
  const std::size_t n = filter.taps.size();
  if (n == 0) return 0.0;
  const std::size_t m = (n - 1) / 2;
  const double w = 2.0 * std::numbers::pi * frequency_hz / filter.sample_rate_hz;
  double a = filter.taps[m];
  for (std::size_t k = 1; k <= m; ++k) a += 2.0 * filter.taps[m + k] * std::cos(w * static_cast<double>(k));
  return a;
}

FirDesignSummary designLowPassFir(const FirDesignOptions& options, FirFilter* filter) {
  FirDesignSummary summary;
  if (!options.isValid(&summary.message)) return summary;
  const double fs = options.sample_rate_hz;
  const double A = options.stopband_attenuation_db;
  const double delta = std::pow(10.0, -A / 20.0);
  const double dw = 2.0 * std::numbers::pi * options.transition_hz / fs;
  std::size_t n = static_cast<std::size_t>(std::ceil((A - 7.95) / (2.285 * dw))) + 1;
  n = std::max<std::size_t>(n, 3);
  if (n % 2 == 0) ++n;
  FirFilter f;
  f.sample_rate_hz = fs;
  f.passband_edge_hz = options.cutoff_hz - 0.5 * options.transition_hz;
  f.stopband_edge_hz = options.cutoff_hz + 0.5 * options.transition_hz;
  f.kaiser_beta = kaiserBeta(A);
  const int grid = 2000;
  for (;;) {
    if (n > options.max_taps) {
      summary.status = SeriesStatus::InvalidOptions;
      summary.message = "the specification needs more than max_taps = " + std::to_string(options.max_taps) + " taps";
      return summary;
    }
    kaiserSinc(n, f.kaiser_beta, options.cutoff_hz / fs, &f.taps);
    double ripple = 0.0, stop = 0.0;
    for (int i = 0; i <= grid; ++i) {
      const double fp = f.passband_edge_hz * i / grid;
      ripple = std::max(ripple, std::abs(firAmplitude(f, fp) - 1.0));
      const double fsb = f.stopband_edge_hz + (0.5 * fs - f.stopband_edge_hz) * i / grid;
      stop = std::max(stop, std::abs(firAmplitude(f, fsb)));
    }
    f.measured_passband_ripple = ripple;
    f.measured_stopband_gain_db = 20.0 * std::log10(std::max(stop, 1e-300));
    if (ripple <= delta && stop <= delta) break;
    n += 2;
  }
  *filter = std::move(f);
  summary.status = SeriesStatus::Ok;
  return summary;
}

namespace {
SeriesCheck checkFirInput(const FirFilter& filter, std::span<const double> in, std::span<double> out) {
  if (out.size() != in.size()) return {SeriesStatus::SizeMismatch, 0};
  if (filter.taps.empty() || in.size() < 2) return {SeriesStatus::TooShort, in.size()};
  for (std::size_t k = 0; k < in.size(); ++k)
    if (!std::isfinite(in[k])) return {SeriesStatus::NonFinite, k};
  return {};
}
}  // namespace

SeriesCheck applyZeroPhase(const FirFilter& filter, std::span<const double> in, std::span<double> out) noexcept {
  const SeriesCheck check = checkFirInput(filter, in, out);
  if (!check.ok()) return check;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(in.size());
  const std::ptrdiff_t m = static_cast<std::ptrdiff_t>(filter.delaySamples());
  // Odd reflection about the end samples; repeated reflection for records shorter than the filter.
  // x_{-j} = 2 x_0 - x_j and x_{n-1+j} = 2 x_{n-1} - x_{n-1-j}, clamped for records shorter than the filter.
  auto sample = [&](std::ptrdiff_t j) {
    if (j < 0) return 2.0 * in[0] - in[std::min(-j, n - 1)];
    if (j >= n) return 2.0 * in[n - 1] - in[std::max<std::ptrdiff_t>(2 * (n - 1) - j, 0)];
    return in[j];
  };
  const double* h = filter.taps.data();
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    double acc = 0.0;
    if (k - m >= 0 && k + m < n) {
      const double* x = in.data() + (k - m);
      for (std::ptrdiff_t j = 0; j <= 2 * m; ++j) acc += h[j] * x[j];
    } else {
      for (std::ptrdiff_t j = 0; j <= 2 * m; ++j) acc += h[j] * sample(k + j - m);
    }
    out[k] = acc;
  }
  return {};
}

SeriesCheck applyCausal(const FirFilter& filter, std::span<const double> in, std::span<double> out) noexcept {
  const SeriesCheck check = checkFirInput(filter, in, out);
  if (!check.ok()) return check;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(in.size());
  const std::ptrdiff_t len = static_cast<std::ptrdiff_t>(filter.taps.size());
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    double acc = 0.0;
    for (std::ptrdiff_t j = 0; j < len; ++j) acc += filter.taps[j] * in[std::max<std::ptrdiff_t>(k - j, 0)];
    out[k] = acc;
  }
  return {};
}

CausalFir::CausalFir(const FirFilter& filter) : taps_(filter.taps), history_(filter.taps.size(), 0.0) {}

void CausalFir::reset(double value) noexcept {
  std::fill(history_.begin(), history_.end(), value);
  head_ = 0;
  primed_ = true;
}

double CausalFir::step(double x) noexcept {
  if (history_.empty()) return x;
  if (!primed_) reset(x);
  head_ = head_ == 0 ? history_.size() - 1 : head_ - 1;
  history_[head_] = x;
  double acc = 0.0;
  const std::size_t n = history_.size();
  for (std::size_t j = 0; j < n; ++j) {
    std::size_t idx = head_ + j;
    if (idx >= n) idx -= n;
    acc += taps_[j] * history_[idx];
  }
  return acc;
}

}  // namespace hexapose::imu
