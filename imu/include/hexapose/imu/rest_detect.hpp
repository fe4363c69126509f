#pragma once
/// Finds the move window of a single finite move that starts and ends at rest (paper
/// section 3, step 4 needs the end of motion), from the acceleration alone.
///
/// Acceleration cannot tell rest from constant velocity, so only the rest *before* the
/// first departure and *after* the last departure is detected; everything between is the
/// move. The test statistic is the centred moving average m_k of a over `window_s`:
///   - rest levels L_before, L_after: medians of a over the first and last `min_rest_s`;
///   - noise sigma: 1.4826 * median|a_k - a_{k-1}| / sqrt(2) over those two segments (robust
///     to the move and to a slow drift);
///   - band half-width thr = max(threshold_floor, threshold_sigma * sigma / sqrt(W)), W the
///     number of samples averaged;
///   - the move starts at the first k with |m_k - L_before| > thr and ends at the last k with
///     |m_k - L_after| > thr; the window is widened by W/2 samples plus `margin_s` each side.
/// NoRestBefore / NoRestAfter when the move leaves less than `min_rest_s` of rest at an end,
/// NoRestAfter also when the end level differs from the start level by more than
/// `max_level_change` (constant acceleration looks steady but is not rest);
/// NoMove when the band is never left.
#include <cstddef>
#include <span>
#include <string>

#include "hexapose/imu/integrate.hpp"

namespace hexapose::imu {

struct RestDetectOptions {
  double window_s = 0.02;         ///< moving-average length [s]
  double min_rest_s = 0.1;        ///< rest required before and after the move [s]
  double threshold_sigma = 8.0;   ///< band half-width in standard deviations of m_k
  double threshold_floor = 0.02;  ///< absolute lower bound of the band half-width [m/s^2]
  double margin_s = 0.01;         ///< extra widening of the window on each side [s]
  /// Largest accepted |L_after - L_before| [m/s^2]: a bias drifts slowly, so a larger step
  /// means the record ends (or starts) accelerating, not at rest: NoRestAfter.
  double max_level_change = 0.05;
  bool isValid(std::string* why) const;
};

struct MoveWindow {
  std::size_t begin = 0;                                   ///< first sample of the window
  std::size_t end = 0;                                     ///< last sample of the window (inclusive)
  double t0 = 0.0, t1 = 0.0;                               ///< t[begin], t[end] [s]
  double rest_level_before = 0.0, rest_level_after = 0.0;  ///< [m/s^2]
  double noise_sigma = 0.0;                                ///< per-sample noise estimate [m/s^2]
  double threshold = 0.0;                                  ///< band half-width used [m/s^2]
};

struct RestDetectSummary {
  SeriesStatus status = SeriesStatus::InvalidOptions;
  std::size_t index = 0;  ///< offending sample for NonFinite / NonMonotonicTime / NoRest*
  MoveWindow window;
  bool ok() const { return status == SeriesStatus::Ok; }
};

/// Detects the move window of (t [s], a [m/s^2]). Needs at least 2 min_rest_s of record
/// and 8 samples (TooShort otherwise). Allocates a scratch buffer; never throws.
RestDetectSummary detectMoveWindow(std::span<const double> t, std::span<const double> a,
                                   const RestDetectOptions& options = {});

}  // namespace hexapose::imu
