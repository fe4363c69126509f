#pragma once
/// Cumulative numerical integration of a sampled signal (paper section 3, step 3), and the
/// status type shared by the 1-D error-reduction chain (fir, integrate, reconstruct,
/// rest_detect, smoother).
///
/// All functions take the sample times `t` [s] (strictly increasing, equal or unequal
/// steps) or a constant step `dt` [s], write into caller-owned spans, allocate nothing and
/// never throw: a bad input comes back as a status naming the offending sample.
#include <cstddef>
#include <span>

#include "hexapose/core/enum_table.hpp"

namespace hexapose::imu {

/// Outcome of a numerical function of the 1-D chain.
enum class SeriesStatus {
  Ok,
  TooShort,          ///< fewer samples than the method needs (see the function)
  SizeMismatch,      ///< input and output spans differ in length
  NonFinite,         ///< NaN or Inf in an input (index = first such sample)
  NonMonotonicTime,  ///< t[index] <= t[index-1]: duplicate or decreasing time
  InvalidOptions,    ///< an options struct failed isValid()
  NoRestBefore,      ///< reconstruction needs rest before the move and found none
  NoRestAfter,       ///< reconstruction needs rest after the move and found none
  NoMove,            ///< the record is at rest throughout (no move window to find)
  OutsideRecord,     ///< a requested window does not lie inside the record
  Diverged,          ///< a filter covariance lost positive definiteness or became non-finite
};

inline constexpr EnumName<SeriesStatus> kSeriesStatusNames[] = {
    {SeriesStatus::Ok, "ok"},
    {SeriesStatus::TooShort, "too_short"},
    {SeriesStatus::SizeMismatch, "size_mismatch"},
    {SeriesStatus::NonFinite, "non_finite"},
    {SeriesStatus::NonMonotonicTime, "non_monotonic_time"},
    {SeriesStatus::InvalidOptions, "invalid_options"},
    {SeriesStatus::NoRestBefore, "no_rest_before"},
    {SeriesStatus::NoRestAfter, "no_rest_after"},
    {SeriesStatus::NoMove, "no_move"},
    {SeriesStatus::OutsideRecord, "outside_record"},
    {SeriesStatus::Diverged, "diverged"},
};
HEXAPOSE_ENUM_TABLE(SeriesStatus, kSeriesStatusNames, Diverged);
using ::hexapose::toString;

/// Status plus the index of the offending sample (0 when not applicable).
struct SeriesCheck {
  SeriesStatus status = SeriesStatus::Ok;
  std::size_t index = 0;
  bool ok() const { return status == SeriesStatus::Ok; }
};

/// Checks a record: sizes equal, at least `min_samples`, t strictly increasing, every
/// value finite. `y` may be empty (only t is checked).
SeriesCheck validateSeries(std::span<const double> t, std::span<const double> y, std::size_t min_samples) noexcept;

enum class IntegrationRule {
  /// Left rectangle: F_k = F_{k-1} + h_k f_{k-1}. First order in the step h.
  Rectangle,
  /// Trapezoid: F_k = F_{k-1} + h_k (f_{k-1} + f_k) / 2. Second order.
  Trapezoid,
  /// Simpson: composite Simpson over pairs of steps at even k; at odd k the last single
  /// step is integrated with the parabola through samples k-1, k, k+1 (k-2, k-1, k at the
  /// end of the record). Unequal steps use the parabola through the actual times, so the
  /// rule is fourth order at every sample for equal steps and smoothly varying steps.
  Simpson,
};

inline constexpr EnumName<IntegrationRule> kIntegrationRuleNames[] = {
    {IntegrationRule::Rectangle, "rectangle"},
    {IntegrationRule::Trapezoid, "trapezoid"},
    {IntegrationRule::Simpson, "simpson"},
};
HEXAPOSE_ENUM_TABLE(IntegrationRule, kIntegrationRuleNames, Simpson);
using ::hexapose::toString;

/// Minimum record length for a rule: 2 samples (rectangle, trapezoid), 3 (Simpson).
std::size_t minimumSamples(IntegrationRule rule);

/// Cumulative integral F(t_k) = initial + \int_{t_0}^{t_k} f dt at every sample.
/// `t` [s] strictly increasing; `f` in any unit U, `out` in U*s, `out.size() == f.size()`.
/// Status: TooShort, SizeMismatch, NonFinite, NonMonotonicTime (index names the sample).
/// `out` may alias `f` only for Rectangle and Trapezoid.
SeriesCheck integrateCumulative(IntegrationRule rule, std::span<const double> t, std::span<const double> f,
                                double initial, std::span<double> out) noexcept;

/// The same with a constant step `dt` [s] (> 0).
SeriesCheck integrateCumulative(IntegrationRule rule, double dt, std::span<const double> f, double initial,
                                std::span<double> out) noexcept;

}  // namespace hexapose::imu
