#include "hexapose/io/csv_stream.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "hexapose/io/errors.hpp"

namespace hexapose::io {
namespace {

const std::vector<std::string> kImuColumns = {"t", "ax", "ay", "az", "wx", "wy", "wz"};
const std::vector<std::string> kLengthColumns = {"t", "l1", "l2", "l3", "l4", "l5", "l6"};
const std::vector<std::string> kPoseColumns = {"t", "x", "y", "z", "qw", "qx", "qy", "qz"};

// A file with a header and no data row is an error, as for the whole-file readers.
bool endOrEmpty(const CsvReader& reader, int64_t rows) {
  if (rows == 0) throwAt(reader.path(), reader.line(), "no data rows after the header");
  return false;
}

}  // namespace

void TimeCheck::check(double t, const std::string& path, long line, const char* column) {
  if (rows_ > 0) {
    if (!(t > previous_)) {
      throwAt(path, line,
              std::string("time '") + column + "' must increase strictly, but " + std::to_string(t) +
                  (t == previous_ ? " repeats the previous row" : " is before the previous row's ") +
                  (t == previous_ ? std::string() : std::to_string(previous_)));
    }
    const double dt = t - previous_;
    if (rows_ == 1) {
      first_dt_ = dt;
    } else if (max_gap_factor_ > 0.0 && dt > max_gap_factor_ * first_dt_) {
      throwAt(path, line,
              "a gap in the sampling: t = " + std::to_string(t) + " is " + std::to_string(dt) +
                  " s after the previous row, the record is sampled every " + std::to_string(first_dt_) + " s");
    }
  }
  previous_ = t;
  ++rows_;
}

TimedCsvStream::TimedCsvStream(std::string path, std::vector<std::string> columns, double max_gap_factor)
    : reader_(std::move(path), std::move(columns)), time_(max_gap_factor) {}

bool TimedCsvStream::nextRow(std::span<double> c) {
  if (!reader_.next(c)) return endOrEmpty(reader_, rows_);
  time_.check(c[0], reader_.path(), reader_.line());
  return true;
}

ImuCsvStream::ImuCsvStream(std::string path, double max_gap_factor)
    : TimedCsvStream(std::move(path), kImuColumns, max_gap_factor) {}

bool ImuCsvStream::next(imu::ImuSample* sample) {
  double c[7];
  if (!nextRow(c)) return false;
  *sample = {c[0], Vec3(c[1], c[2], c[3]), Vec3(c[4], c[5], c[6])};
  accept();
  return true;
}

LengthsCsvStream::LengthsCsvStream(std::string path, double max_gap_factor)
    : TimedCsvStream(std::move(path), kLengthColumns, max_gap_factor) {}

bool LengthsCsvStream::next(double* t, StrutLengths* lengths) {
  double c[7];
  if (!nextRow(c)) return false;
  for (int k = 0; k < 6; ++k) {
    if (!(c[k + 1] > 0.0)) {
      throwAt(reader_.path(), reader_.line(), "l" + std::to_string(k + 1) + " must be a positive length in m");
    }
    (*lengths)[k] = c[k + 1];
  }
  *t = c[0];
  accept();
  return true;
}

PoseCsvStream::PoseCsvStream(std::string path, double max_gap_factor)
    : TimedCsvStream(std::move(path), kPoseColumns, max_gap_factor) {}

bool PoseCsvStream::next(double* t, Pose* T_b_p) {
  double c[8];
  if (!nextRow(c)) return false;
  const Eigen::Quaterniond q(c[4], c[5], c[6], c[7]);
  if (std::abs(q.norm() - 1.0) > 1e-6) {
    throwAt(reader_.path(), reader_.line(),
            "quaternion (qw, qx, qy, qz) has norm " + std::to_string(q.norm()) +
                ", expected a unit quaternion (within 1e-6)");
  }
  *t = c[0];
  *T_b_p = Pose::fromQuaternion(q, Vec3(c[1], c[2], c[3]));
  accept();
  return true;
}

void requireSameTime(double t_a, const std::string& path_a, double t_b, const std::string& path_b, long line_b,
                     int64_t row) {
  if (std::abs(t_a - t_b) > 1e-9) {
    throwAt(path_b, line_b,
            "t = " + std::to_string(t_b) + " but row " + std::to_string(row) + " of " + path_a +
                " has t = " + std::to_string(t_a) + ": the files must be sampled at the same times" +
                (t_b > t_a ? " (rows missing here: a gap)" : ""));
  }
}

JoinedRecordReader::JoinedRecordReader(const std::string& imu, const std::string& encoders,
                                       const std::string& commanded, const std::string& truth, double max_gap_factor)
    : imu_(imu, max_gap_factor), encoders_(encoders), commanded_(commanded) {
  if (!truth.empty()) truth_ = std::make_unique<PoseCsvStream>(truth);
}

namespace {

// The file that ended first names the row count; the one with rows left names its line.
[[noreturn]] void countMismatch(const std::string& longer, long line, const std::string& shorter, int64_t rows) {
  throwAt(longer, line,
          "a data row beyond the " + std::to_string(rows) + " data rows of " + shorter +
              ": the files must be sampled at the same times");
}

}  // namespace

bool JoinedRecordReader::next(RecordRow* row) {
  const bool more = imu_.next(&row->imu);
  double t = 0.0;
  const auto follow = [&](auto& stream, auto* value) {
    const bool has = stream.next(&t, value);
    if (has && !more) countMismatch(stream.path(), stream.line(), imu_.path(), rows_);
    if (!has && more) countMismatch(imu_.path(), imu_.line(), stream.path(), rows_);
    if (has) requireSameTime(row->imu.t, imu_.path(), t, stream.path(), stream.line(), rows_ + 1);
  };
  follow(encoders_, &row->encoders);
  follow(commanded_, &row->commanded);
  row->commanded_line = commanded_.line();
  if (truth_) follow(*truth_, &row->T_b_p_truth);
  if (!more) return false;
  row->index = rows_++;
  return true;
}

double JoinedRecordReader::fractionRead() const { return imu_.reader().fractionRead(); }

RecordedExperimentReader::RecordedExperimentReader(const Geometry& geometry, const std::string& imu,
                                                   const std::string& encoders, const std::string& commanded,
                                                   const std::string& truth)
    : files_(imu, encoders, commanded, truth), commanded_(geometry) {
  if (!files_.next(&first_[0]) || !files_.next(&first_[1])) throwAt(imu, 0, "need at least 2 samples");
  rate_hz_ = 1.0 / (first_[1].imu.t - first_[0].imu.t);
}

bool RecordedExperimentReader::next(RecordRow* row) {
  if (pending_ < 2) {
    *row = first_[pending_++];
  } else if (!files_.next(row)) {
    return false;
  }
  const FkSummary s = commanded_.next(row->commanded, &row->T_b_p_commanded);
  if (!s.converged()) {
    throwAt(files_.commanded().path(), row->commanded_line,
            std::string("commanded lengths reach no pose (forward kinematics: ") + toString(s.status) + ")");
  }
  return true;
}

}  // namespace hexapose::io
