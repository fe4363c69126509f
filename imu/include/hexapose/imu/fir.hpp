#pragma once
/// FIR low-pass filter (paper section 3, step 1): a linear-phase windowed-sinc design with a
/// Kaiser window, applied with zero phase offline or causally with a known delay.
///
/// Band edges: `cutoff_hz` is the centre of the transition band (the ideal sinc cut-off,
/// where the gain is about 0.5); the passband ends at cutoff - transition/2 and the stopband
/// starts at cutoff + transition/2. A Kaiser design has the same ripple delta in both bands,
/// delta = 10^(-A/20) for the stopband attenuation A [dB], so the passband gain stays within
/// 1 +- delta. The design measures its response on a dense grid and lengthens the filter
/// until both bands meet the specification (the Kaiser length formula is an estimate).
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "hexapose/imu/integrate.hpp"

namespace hexapose::imu {

struct FirDesignOptions {
  double sample_rate_hz = 1000.0;         ///< [Hz]
  double cutoff_hz = 100.0;               ///< centre of the transition band [Hz]
  double transition_hz = 40.0;            ///< width of the transition band [Hz]
  double stopband_attenuation_db = 60.0;  ///< A [dB], > 0
  std::size_t max_taps = 4001;            ///< design fails (InvalidOptions) beyond this length
  bool isValid(std::string* why) const;
};

/// An odd-length, symmetric (type I) low-pass FIR. Immutable once designed.
struct FirFilter {
  std::vector<double> taps;  ///< h[0..N-1], sum = 1 (unit DC gain)
  double sample_rate_hz = 0.0;
  double passband_edge_hz = 0.0;
  double stopband_edge_hz = 0.0;
  double kaiser_beta = 0.0;
  double measured_passband_ripple = 0.0;   ///< max |H(f) - 1| for f <= passband edge (linear)
  double measured_stopband_gain_db = 0.0;  ///< max 20 log10 |H(f)| for f >= stopband edge
  /// Group delay of the causal application: (N - 1)/2 samples.
  std::size_t delaySamples() const { return taps.empty() ? 0 : (taps.size() - 1) / 2; }
  double delaySeconds() const { return static_cast<double>(delaySamples()) / sample_rate_hz; }
};

struct FirDesignSummary {
  SeriesStatus status = SeriesStatus::InvalidOptions;
  std::string message;  ///< why the design failed (empty on success)
  bool ok() const { return status == SeriesStatus::Ok; }
};

/// Designs the Kaiser-window low-pass of `options` into `filter`.
FirDesignSummary designLowPassFir(const FirDesignOptions& options, FirFilter* filter);

/// Amplitude response H(f) of the (zero-phase) filter at `frequency_hz` [Hz]: real, signed.
double firAmplitude(const FirFilter& filter, double frequency_hz) noexcept;

/// Zero-phase offline application: y_k = sum_j h_j x_{k + j - (N-1)/2}. Beyond the record
/// the input is continued by odd reflection about the end samples (2 x_0 - x_j), which
/// keeps a constant or linear trend (a bias, a rest level) undistorted at the edges.
/// `out.size() == in.size() >= 2`; `out` must not alias `in`. Status: TooShort, SizeMismatch,
/// NonFinite.
SeriesCheck applyZeroPhase(const FirFilter& filter, std::span<const double> in, std::span<double> out) noexcept;

/// Causal application: y_k = sum_j h_j x_{k - j}, with x_{k<0} = x_0 (the record starts at
/// rest). The output lags the input by `filter.delaySamples()` samples; compare y_k with
/// the input at t_k - filter.delaySeconds(). Same statuses as applyZeroPhase.
SeriesCheck applyCausal(const FirFilter& filter, std::span<const double> in, std::span<double> out) noexcept;

/// Streaming causal filter for a control loop: preallocated ring buffer, `step` allocates
/// nothing and throws nothing. Output lags by filter.delaySamples().
class CausalFir {
 public:
  explicit CausalFir(const FirFilter& filter);
  /// Fills the history with `value` (for a record that starts at rest at that level).
  void reset(double value) noexcept;
  /// Pushes one sample, returns the filtered value (NaN in gives NaN out until it leaves
  /// the history, so the caller sees it).
  double step(double x) noexcept;

 private:
  std::vector<double> taps_;
  std::vector<double> history_;
  std::size_t head_ = 0;
  bool primed_ = false;
};

}  // namespace hexapose::imu
