#pragma once
/// `estimate.csv` (docs/formats.md sections 8 and 16) written one row per sample as the
/// run goes: the fused pose, status, FK iterations and seed fallback, the strut corrections
/// and, with a truth, the TCP error. What is known only at the end (the integrity monitor's
/// counts, the final backlash and compliance states) follows the last row as `#` lines; a
/// run stopped by bad input ends with a `# stopped at file:line: ...` line instead, after
/// every row processed before it.
#include <string>
#include <vector>

#include "hexapose/fusion/pipeline.hpp"
#include "hexapose/io/csv.hpp"

namespace hexapose::io {

class EstimateCsvWriter {
 public:
  /// Opens `path` and writes the header; `p_p_tcp` is the geometry's TCP in p [m].
  EstimateCsvWriter(const std::string& path, bool with_truth, const Vec3& p_p_tcp);
  /// One row; `T_b_p_truth` is used only with a truth.
  void write(const fusion::PipelineSample& sample, const Pose& T_b_p_truth);
  /// The trailer lines, then closes (throws InputError on a write error).
  void finish(const std::vector<std::string>& trailer);
  /// Ends the file after the rows written so far with `# stopped at <where>` and closes;
  /// never throws (it runs while another error is on its way to the user).
  void stop(const std::string& where) noexcept;
  int64_t rows() const { return rows_; }

 private:
  CsvWriter out_;
  bool with_truth_;
  Vec3 p_p_tcp_;
  int64_t rows_ = 0;
};

}  // namespace hexapose::io
