#pragma once
/// Progress of a command over a long record, on stderr: samples done, rate, time left.
/// Shown only when stderr is a terminal (isatty) and the run has lasted a few seconds;
/// silent otherwise, so logs and pipes never see it.
#include <chrono>
#include <cstdint>
#include <string>

namespace hexapose::io {

class Progress {
 public:
  /// `label` starts the line (e.g. "hexapose estimate"); `total` samples, 0 if unknown.
  explicit Progress(std::string label, int64_t total = 0);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  /// `done` samples so far; `fraction` of the input read in [0, 1] for the time left when
  /// the total is unknown (< 0: unknown). Cheap: prints at most twice a second.
  void update(int64_t done, double fraction = -1.0);
  /// Clears the line (call before printing results).
  void finish();
  bool enabled() const { return enabled_; }

 private:
  std::string label_;
  int64_t total_;
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace hexapose::io
