#pragma once
/// Long records (issue 15): a record too long for one problem is cut into chunks at rests and
/// identified chunk by chunk, the chunks' fits combined by their information.
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include "hexapose/commission/identify.hpp"

namespace hexapose::commission {

/// Gives the next chunk of a long record (consecutive pieces on one clock) in *chunk; false at
/// the end, or with a message in *why when the input is bad.
using ChunkSource = std::function<bool(CommissioningRecord* chunk, std::string* why)>;

/// A record too long for one problem (issue 15), identified chunk by chunk: each chunk is one
/// identifyMachine problem (its own deviation spline and initial play, the shared prior), and
/// its fit x_i (in the tangent space of the free parameters, from the prior) and information
/// L_i (the inverse of its joint covariance, spline and initial play marginalised) are
/// combined as independent measurements of one parameter vector, each chunk's copy of the
/// prior (information L_0) counted once:
///   L = sum_i (L_i - L_0) + L_0,   L x = sum_i L_i x_i,   covariance L^-1.
/// Exact for a linear model; here each chunk is linearised at its own fit, and a chunk does not
/// know where the play sits at its cut (it models an unknown centred start, while after a
/// move the play rests on a flank): on exact data the combined fit is within 10 % of each
/// parameter's distance from the nominal (tests/commission), not exact. Memory is that of one
/// chunk; every chunk passes checkRecord(max_encoder_gap) and must have a covariance.
///
/// Decimation (`chunk_every` = k > 1), for records whose whole solve would take too long (at
/// about 5 CPU-s of solve per record second, 30 minutes is hours): only chunks 1, k + 1,
/// 2k + 1, ... are solved and combined; the others are read and checked, then dropped
/// (IdentifyResult::chunks_skipped, samples_skipped; chunk_starts lists the chunks solved). The
/// result is the information of the chunks solved only: its sigmas are about sqrt(k) wider
/// than the whole record's would be, and honest for that. Time and memory are those of the
/// chunks solved plus reading the record. With a periodic excitation, choose k so that the
/// chunks solved fall at different phases of it (k chunks not a whole number of periods).
IdentifyResult identifyInChunks(const ChunkSource& next, const fusion::MachineModel& prior,
                                const IdentifyOptions& options, double max_encoder_gap, int chunk_every = 1);

/// The line `commission` prints about a decimated result (r.chunks_skipped > 0): how many chunks
/// of how many were solved, their share of the record [s] at `rate_hz`, and their start times.
std::string describeDecimation(const IdentifyResult& r, double rate_hz, int chunk_every);

/// True when the commanded lengths at samples i - 2 .. i + 2 are equal (within 0.1 nm): the
/// machine is at rest there, a place to cut a record into chunks (the commanded acceleration
/// at a chunk's ends, which the chunk cannot difference, is zero).
bool commandedAtRest(const std::vector<StrutLengths>& commanded, size_t i);

/// Cuts a stream of samples into chunks: at least `rows` samples each, cut at the first rest
/// after that (commandedAtRest; if none within another `rows` samples, cut at `rows`); a tail
/// shorter than half a chunk joins the last chunk. Holds at most the last chunk and the
/// samples after it (its memory is that of two chunks of raw samples).
class ChunkBuilder {
 public:
  ChunkBuilder(const Geometry& geometry, const Vec3& g_b, const RecordSources& sources, size_t rows);
  void push(const imu::ImuSample& imu, const StrutLengths& encoders, const StrutLengths& commanded);
  /// A chunk can be taken before the input ends (one more chunk is complete after it).
  bool hasChunk() const { return done_.size() >= 2; }
  /// The next chunk; call it when hasChunk() or when the input has ended (then the rest, in
  /// at most two chunks). False when nothing is left.
  bool take(CommissioningRecord* chunk);

 private:
  CommissioningRecord empty() const;
  CommissioningRecord pending_;
  std::deque<CommissioningRecord> done_;
  size_t rows_;
};

/// A ChunkSource over an in-memory record (a ChunkBuilder over its samples, `chunk_seconds`
/// per chunk at the record's rate). `record` must outlive the source.
ChunkSource chunksOf(const CommissioningRecord& record, double chunk_seconds);

}  // namespace hexapose::commission
