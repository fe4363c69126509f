#include "hexapose/io/estimate_csv.hpp"

namespace hexapose::io {
namespace {

std::vector<std::string> columns(bool with_truth) {
  std::vector<std::string> c = {
      "t",   "x",   "y",   "z",   "qw",  "qx", "qy", "qz", "status", "fk_iterations", "fk_seed_fallback",
      "dl1", "dl2", "dl3", "dl4", "dl5", "dl6"};
  if (with_truth) {
    for (const char* name : {"tcp_err_x", "tcp_err_y", "tcp_err_z"}) c.emplace_back(name);
  }
  return c;
}

const char* const kHeader =
    "hexapose estimate: fused platform pose q_b_p (m), status of the corrector and its integrity monitor "
    "(encoder_fallback: the encoder FK plus a bounded correction), strut corrections dl to add to the commanded "
    "lengths (m), TCP error against the truth (m) when a truth is given; written as the record streams, the "
    "integrity and filter summary follows the last row";

}  // namespace

EstimateCsvWriter::EstimateCsvWriter(const std::string& path, bool with_truth, const Vec3& p_p_tcp)
    : out_(path, columns(with_truth), {kHeader}), with_truth_(with_truth), p_p_tcp_(p_p_tcp) {}

void EstimateCsvWriter::write(const fusion::PipelineSample& sample, const Pose& T_b_p_truth) {
  const fusion::CorrectorOutput& o = sample.output;
  const Eigen::Quaterniond q = o.T_b_p_fused.quaternion();
  out_ << o.t << o.T_b_p_fused.p.x() << o.T_b_p_fused.p.y() << o.T_b_p_fused.p.z() << q.w() << q.x() << q.y() << q.z();
  out_.text(fusion::toString(sample.status))
      << static_cast<double>(o.fk.iterations) << (o.fk_used_fallback ? 1.0 : 0.0);
  for (int i = 0; i < 6; ++i) out_ << o.strut_corrections[i];
  if (with_truth_) {
    const Vec3 err = o.p_b_tcp - T_b_p_truth.act(p_p_tcp_);
    out_ << err.x() << err.y() << err.z();
  }
  out_.endRow();
  ++rows_;
}

void EstimateCsvWriter::finish(const std::vector<std::string>& trailer) {
  for (const std::string& line : trailer) out_.comment(line);
  out_.close();
}

void EstimateCsvWriter::stop(const std::string& where) noexcept {
  try {
    out_.comment("stopped at " + where + "; " + std::to_string(rows_) + " rows written before it");
    out_.close();
  } catch (...) {
    // the error that stopped the run is the one to report
  }
}

}  // namespace hexapose::io
