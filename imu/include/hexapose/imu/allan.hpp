#pragma once
/// Overlapping Allan deviation of a sampled rate-type signal (accelerometer or gyro output
/// at a fixed rate) and the fit of the three classic noise terms (IEEE Std 952 notation):
///   sigma^2(tau) = N^2 / tau + (2 ln 2 / pi) B^2 + K^2 tau / 3
/// N white-noise density [u/sqrt(Hz)], B bias instability (flicker floor) [u], K random walk
/// [u/sqrt(s)], with u the signal's unit (m/s^2 or rad/s).
///
/// Streaming: an AllanAccumulator takes samples one at a time and stores only their running
/// sum (one double per sample, in fixed-size blocks, so memory never exceeds the samples and
/// never reallocates); the deviation is computed from those sums at the end.
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "hexapose/core/enum_table.hpp"

namespace hexapose::imu {

struct AllanPoint {
  double tau = 0.0;             ///< averaging time m * dt [s]
  double deviation = 0.0;       ///< overlapping Allan deviation [u]
  long cluster_size = 0;        ///< m samples per cluster
  double relative_error = 0.0;  ///< approximate 1-sigma relative uncertainty of `deviation`
};

/// Accumulates samples of one axis; the first sample's value is subtracted from every
/// sample before summing (the Allan deviation does not see a constant), which keeps the
/// running sum small and precise on long records.
class AllanAccumulator {
 public:
  AllanAccumulator();
  void push(double x);
  size_t size() const { return count_; }
  /// Allan deviation at cluster sizes spaced `points_per_decade` per decade from m = 1 up
  /// to m = n / 9 (at least 8 clusters). dt: sample interval [s].
  std::vector<AllanPoint> compute(double dt, int points_per_decade = 10) const;

 private:
  // theta_k = sum of the first k samples (theta_0 = 0) at position k, in blocks of kBlock.
  static constexpr size_t kBlock = 1 << 20;
  std::vector<std::unique_ptr<double[]>> blocks_;
  size_t count_ = 0;
  double first_ = 0.0;
  double running_ = 0.0;
};

/// Convenience: the deviation of a whole record.
std::vector<AllanPoint> allanDeviation(std::span<const double> samples, double dt, int points_per_decade = 10);

enum class AllanFitStatus {
  Ok,
  TooFewPoints,  ///< fewer than 3 usable points
  NonFinite,
};
inline constexpr EnumName<AllanFitStatus> kAllanFitStatusNames[] = {
    {AllanFitStatus::Ok, "ok"},
    {AllanFitStatus::TooFewPoints, "too_few_points"},
    {AllanFitStatus::NonFinite, "non_finite"},
};
HEXAPOSE_ENUM_TABLE(AllanFitStatus, kAllanFitStatusNames, NonFinite);
using ::hexapose::toString;

/// The fitted noise terms. A term the data does not support is 0.
struct AllanFit {
  AllanFitStatus status = AllanFitStatus::TooFewPoints;
  double white_density = 0.0;          ///< N [u/sqrt(Hz)]
  double bias_instability = 0.0;       ///< B [u]
  double random_walk = 0.0;            ///< K [u/sqrt(s)]
  double rms_relative_residual = 0.0;  ///< of sigma^2, over the points used
  int points_used = 0;
};

/// Weighted least squares of sigma^2(tau) on (N^2, B^2, K^2) with the non-negativity of
/// each term enforced (the best of all term subsets); each point weighted by its
/// relative uncertainty, so the short-tau points with many clusters count most.
AllanFit fitAllan(std::span<const AllanPoint> points);

}  // namespace hexapose::imu
