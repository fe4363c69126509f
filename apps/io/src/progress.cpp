#include "hexapose/io/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace hexapose::io {
namespace {
constexpr double kQuietSeconds = 2.0;  // a shorter run shows nothing
constexpr double kEverySeconds = 0.5;
}  // namespace

Progress::Progress(std::string label, int64_t total)
    : label_(std::move(label)),
      total_(total),
      enabled_(isatty(fileno(stderr)) == 1),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

Progress::~Progress() { finish(); }

void Progress::update(int64_t done, double fraction) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (elapsed < kQuietSeconds || std::chrono::duration<double>(now - last_).count() < kEverySeconds) return;
  last_ = now;
  if (total_ > 0) fraction = static_cast<double>(done) / static_cast<double>(total_);
  const double rate = static_cast<double>(done) / elapsed;
  char left[48] = "";
  if (fraction > 0.0 && fraction <= 1.0) {
    std::snprintf(left, sizeof left, ", %.0f%%, %.0f s left", 100.0 * fraction, elapsed * (1.0 - fraction) / fraction);
  }
  std::fprintf(stderr, "\r%s: %lld samples, %.0f samples/s%s\033[K", label_.c_str(), static_cast<long long>(done), rate,
               left);
  std::fflush(stderr);
  shown_ = true;
}

void Progress::finish() {
  if (!shown_) return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  shown_ = false;
}

}  // namespace hexapose::io
