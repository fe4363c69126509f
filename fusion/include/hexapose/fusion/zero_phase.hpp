#pragma once
/// Zero-phase filtering of recorded error series (offline: the whole record is known).
#include <span>
#include <vector>

namespace hexapose::fusion {

/// 4th-order Butterworth high-pass at cutoff_hz (two bilinear biquads, prewarped), run
/// forward and backward (zero phase, magnitude squared), with an odd reflection of the ends
/// (3 cutoff periods, at most the record) so a record's offset does not ring. Returns the
/// filtered series, same length; empty input gives empty output. cutoff_hz must lie in
/// (0, rate_hz / 2).
std::vector<double> zeroPhaseHighPass(std::span<const double> x, double rate_hz, double cutoff_hz);

}  // namespace hexapose::fusion
