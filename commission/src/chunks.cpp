#include "hexapose/commission/chunks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

namespace hexapose::commission {
namespace {

void append(CommissioningRecord* to, const CommissioningRecord& from, size_t first, size_t last) {
  const auto a = static_cast<long>(first), b = static_cast<long>(last);
  to->t.insert(to->t.end(), from.t.begin() + a, from.t.begin() + b);
  to->imu.insert(to->imu.end(), from.imu.begin() + a, from.imu.begin() + b);
  to->encoders.insert(to->encoders.end(), from.encoders.begin() + a, from.encoders.begin() + b);
  to->commanded.insert(to->commanded.end(), from.commanded.begin() + a, from.commanded.begin() + b);
}

}  // namespace

bool commandedAtRest(const std::vector<StrutLengths>& commanded, size_t i) {
  if (i < 2 || i + 2 >= commanded.size()) return false;
  for (size_t j = i - 2; j <= i + 2; ++j)
    if ((commanded[j] - commanded[i]).cwiseAbs().maxCoeff() > 1e-10) return false;
  return true;
}

ChunkBuilder::ChunkBuilder(const Geometry& geometry, const Vec3& g_b, const RecordSources& sources, size_t rows)
    : rows_(std::max<size_t>(rows, 3)) {
  pending_.geometry = geometry;
  pending_.g_b = g_b;
  pending_.sources = sources;
}

CommissioningRecord ChunkBuilder::empty() const {
  CommissioningRecord r;
  r.geometry = pending_.geometry;
  r.g_b = pending_.g_b;
  r.sources = pending_.sources;
  return r;
}

void ChunkBuilder::push(const imu::ImuSample& imu, const StrutLengths& encoders, const StrutLengths& commanded) {
  pending_.t.push_back(imu.t);
  pending_.imu.push_back(imu);
  pending_.encoders.push_back(encoders);
  pending_.commanded.push_back(commanded);
  const size_t n = pending_.t.size();
  // The newest sample that can be judged (two after it are in): a rest past `rows`, or `rows`
  // itself once another `rows` samples brought none.
  size_t cut = 0;
  if (n >= rows_ + 3 && commandedAtRest(pending_.commanded, n - 3)) cut = n - 3;
  if (n >= 2 * rows_) cut = rows_;
  if (cut == 0) return;
  CommissioningRecord chunk = empty();
  append(&chunk, pending_, 0, cut);
  CommissioningRecord rest = empty();
  append(&rest, pending_, cut, n);
  done_.push_back(std::move(chunk));
  pending_ = std::move(rest);
}

bool ChunkBuilder::take(CommissioningRecord* chunk) {
  if (done_.size() < 2 && !pending_.t.empty()) {
    // The input has ended: the rest is the last chunk, or joins it when short.
    if (pending_.t.size() < rows_ / 2 && !done_.empty()) {
      append(&done_.back(), pending_, 0, pending_.t.size());
    } else {
      done_.push_back(pending_);
    }
    pending_ = empty();
  }
  if (done_.empty()) return false;
  *chunk = std::move(done_.front());
  done_.pop_front();
  return true;
}

std::string describeDecimation(const IdentifyResult& r, double rate_hz, int chunk_every) {
  char head[256];
  std::snprintf(head, sizeof head,
                "decimated (--chunk-every %d): %d of %d chunks solved (%.1f s of %.1f s), the rest read and checked; "
                "solved chunks from t =",
                chunk_every, r.chunks, r.chunks + r.chunks_skipped, static_cast<double>(r.samples) / rate_hz,
                static_cast<double>(r.samples + r.samples_skipped) / rate_hz);
  std::string line = head;
  for (const double t0 : r.chunk_starts) {
    std::snprintf(head, sizeof head, " %.1f", t0);
    line += head;
  }
  return line + " s";
}

ChunkSource chunksOf(const CommissioningRecord& record, double chunk_seconds) {
  const size_t n = record.t.size();
  const double dt = n > 1 ? (record.t.back() - record.t.front()) / static_cast<double>(n - 1) : 1.0;
  const auto rows = static_cast<size_t>(std::max(3.0, std::round(chunk_seconds / dt)));
  auto builder = std::make_shared<ChunkBuilder>(record.geometry, record.g_b, record.sources, rows);
  auto next = std::make_shared<size_t>(0);
  return [&record, builder, next](CommissioningRecord* chunk, std::string*) {
    for (size_t& i = *next; !builder->hasChunk() && i < record.t.size(); ++i)
      builder->push(record.imu[i], record.encoders[i], record.commanded[i]);
    return builder->take(chunk);
  };
}

}  // namespace hexapose::commission
