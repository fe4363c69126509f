#include "hexapose/imu/rest_detect.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace hexapose::imu {

bool RestDetectOptions::isValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(window_s > 0.0)) return fail("window_s must be > 0");
  if (!(min_rest_s > 0.0)) return fail("min_rest_s must be > 0");
  if (!(threshold_sigma > 0.0)) return fail("threshold_sigma must be > 0");
  if (!(threshold_floor >= 0.0)) return fail("threshold_floor must be >= 0");
  if (!(margin_s >= 0.0)) return fail("margin_s must be >= 0");
  if (!(max_level_change > 0.0)) return fail("max_level_change must be > 0");
  return true;
}

namespace {
double median(std::vector<double> v) {
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  return v[m];
}
}  // namespace

RestDetectSummary detectMoveWindow(std::span<const double> t, std::span<const double> a,
                                   const RestDetectOptions& options) {
  RestDetectSummary s;
  if (!options.isValid(nullptr)) return s;
  const SeriesCheck check = validateSeries(t, a, 8);
  if (!check.ok()) {
    s.status = check.status;
    s.index = check.index;
    return s;
  }
  const std::size_t n = t.size();
  const double dt = (t.back() - t.front()) / static_cast<double>(n - 1);
  const std::size_t n_rest = std::max<std::size_t>(3, static_cast<std::size_t>(std::ceil(options.min_rest_s / dt)));
  if (t.back() - t.front() < 2.0 * options.min_rest_s || 2 * n_rest + 1 > n) {
    s.status = SeriesStatus::TooShort;
    s.index = n;
    return s;
  }
  const std::size_t half = static_cast<std::size_t>(std::round(0.5 * options.window_s / dt));
  const std::size_t w = 2 * half + 1;
  const std::size_t margin = static_cast<std::size_t>(std::round(options.margin_s / dt));

  MoveWindow& win = s.window;
  win.rest_level_before = median({a.begin(), a.begin() + static_cast<std::ptrdiff_t>(n_rest)});
  win.rest_level_after = median({a.end() - static_cast<std::ptrdiff_t>(n_rest), a.end()});
  std::vector<double> diffs;
  diffs.reserve(2 * n_rest);
  for (std::size_t k = 1; k < n_rest; ++k) diffs.push_back(std::abs(a[k] - a[k - 1]));
  for (std::size_t k = n - n_rest + 1; k < n; ++k) diffs.push_back(std::abs(a[k] - a[k - 1]));
  win.noise_sigma = 1.4826 * median(diffs) / std::sqrt(2.0);
  win.threshold =
      std::max(options.threshold_floor, options.threshold_sigma * win.noise_sigma / std::sqrt(static_cast<double>(w)));

  // Centred moving average by prefix sums (window truncated at the record ends).
  std::vector<double> prefix(n + 1, 0.0);
  for (std::size_t k = 0; k < n; ++k) prefix[k + 1] = prefix[k] + a[k];
  auto mean = [&](std::size_t k) {
    const std::size_t lo = k >= half ? k - half : 0;
    const std::size_t hi = std::min(n - 1, k + half);
    return (prefix[hi + 1] - prefix[lo]) / static_cast<double>(hi - lo + 1);
  };
  std::size_t first = n, last = n;
  for (std::size_t k = 0; k < n; ++k) {
    if (std::abs(mean(k) - win.rest_level_before) > win.threshold) {
      first = k;
      break;
    }
  }
  for (std::size_t k = n; k-- > 0;) {
    if (std::abs(mean(k) - win.rest_level_after) > win.threshold) {
      last = k;
      break;
    }
  }
  if (first == n || last == n || last < first) {
    s.status = std::abs(win.rest_level_after - win.rest_level_before) > options.max_level_change
                   ? SeriesStatus::NoRestAfter
                   : SeriesStatus::NoMove;
    return s;
  }
  win.begin = first > half + margin ? first - half - margin : 0;
  win.end = std::min(n - 1, last + half + margin);
  win.t0 = t[win.begin];
  win.t1 = t[win.end];
  if (win.t0 - t.front() < options.min_rest_s) {
    s.status = SeriesStatus::NoRestBefore;
    s.index = first;
    return s;
  }
  if (t.back() - win.t1 < options.min_rest_s) {
    s.status = SeriesStatus::NoRestAfter;
    s.index = last;
    return s;
  }
  if (std::abs(win.rest_level_after - win.rest_level_before) > options.max_level_change) {
    s.status = SeriesStatus::NoRestAfter;
    s.index = n - n_rest;
    return s;
  }
  s.status = SeriesStatus::Ok;
  return s;
}

}  // namespace hexapose::imu
