#pragma once
/// Row-at-a-time readers of the conventions' CSV files (docs/formats.md section 4) and a
/// reader that walks the files of one recorded experiment in lock step by time. Each holds
/// O(1) state (one 4 MiB read buffer per file), so a record of any length streams. Every
/// check is made on the row where it fails, and its InputError names `file:line`: a cell that
/// is not a finite number, a wrong column count, a time that does not increase, a gap in the
/// sampling, a length <= 0, a quaternion that is not unit, two files whose times differ or
/// whose row counts differ.
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "hexapose/fusion/pipeline.hpp"
#include "hexapose/imu/imu_types.hpp"
#include "hexapose/io/csv.hpp"
#include "hexapose/kinematics/pose.hpp"

namespace hexapose::io {

/// Checks a time column row by row: strictly increasing, and (when max_gap_factor > 0) no
/// interval longer than max_gap_factor times the first one (a gap: dropped samples).
class TimeCheck {
 public:
  explicit TimeCheck(double max_gap_factor = 0.0) : max_gap_factor_(max_gap_factor) {}
  /// Throws InputError naming path:line when t breaks the rule; `column` names the column.
  void check(double t, const std::string& path, long line, const char* column = "t");
  /// The first interval [s] (0 before the second row).
  double firstInterval() const { return first_dt_; }

 private:
  double max_gap_factor_;
  double previous_ = 0.0, first_dt_ = 0.0;
  int64_t rows_ = 0;
};

/// What the record streams share: the reader of one file, its time check and the count of
/// accepted rows.
class TimedCsvStream {
 public:
  long line() const { return reader_.line(); }
  const std::string& path() const { return reader_.path(); }
  const CsvReader& reader() const { return reader_; }
  double firstInterval() const { return time_.firstInterval(); }
  int64_t rows() const { return rows_; }

 protected:
  TimedCsvStream(std::string path, std::vector<std::string> columns, double max_gap_factor);
  /// The next row into `c` (one value per column) with its time checked; false at the end of
  /// the file (InputError when the file had no data row). Call accept() once the row's own
  /// checks passed.
  bool nextRow(std::span<double> c);
  void accept() { ++rows_; }

  CsvReader reader_;

 private:
  TimeCheck time_;
  int64_t rows_ = 0;
};

/// Six-axis IMU CSV `t, ax, ay, az, wx, wy, wz` (s, m/s^2, rad/s), t strictly increasing.
class ImuCsvStream : public TimedCsvStream {
 public:
  explicit ImuCsvStream(std::string path, double max_gap_factor = 0.0);
  /// Next row; false at the end of the file (InputError when the file had no data row).
  bool next(imu::ImuSample* sample);
};

/// Strut lengths CSV `t, l1..l6` (s, m): t strictly increasing, every length > 0.
class LengthsCsvStream : public TimedCsvStream {
 public:
  explicit LengthsCsvStream(std::string path, double max_gap_factor = 0.0);
  bool next(double* t, StrutLengths* lengths);
};

/// Pose trajectory CSV `t, x, y, z, qw, qx, qy, qz` (s, m, unit q_b_p): t strictly
/// increasing, quaternion norm within 1e-6 of 1.
class PoseCsvStream : public TimedCsvStream {
 public:
  explicit PoseCsvStream(std::string path, double max_gap_factor = 0.0);
  bool next(double* t, Pose* T_b_p);
};

/// Throws InputError naming `path_b:line_b` when |t_a - t_b| > 1e-9 s (row `row`, 1-based).
void requireSameTime(double t_a, const std::string& path_a, double t_b, const std::string& path_b, long line_b,
                     int64_t row);

/// One row of a recorded experiment: the IMU sample, the encoder and commanded lengths
/// and, when a truth file is given, the reference pose, all at imu.t.
struct RecordRow {
  imu::ImuSample imu;
  StrutLengths encoders = StrutLengths::Zero();
  StrutLengths commanded = StrutLengths::Zero();
  Pose T_b_p_truth;
  Pose T_b_p_commanded;     ///< filled by RecordedExperimentReader (FK of the commanded lengths)
  int64_t index = 0;        ///< 0-based row
  long commanded_line = 0;  ///< line of this row in the commanded file
};

/// The files of one recorded experiment (IMU, encoders, commanded lengths, optional truth)
/// read in lock step: row k of every file must have the IMU's time, and every file must
/// end on the same row. The IMU's time column is also checked for gaps (an interval longer
/// than `max_gap_factor` times the first one).
class JoinedRecordReader {
 public:
  JoinedRecordReader(const std::string& imu, const std::string& encoders, const std::string& commanded,
                     const std::string& truth = "", double max_gap_factor = 1.5);
  /// Next row; false when every file has ended together (InputError otherwise).
  bool next(RecordRow* row);
  bool hasTruth() const { return truth_ != nullptr; }
  /// The IMU's first interval [s]: 1 / rate of the record (0 before the second row).
  double firstInterval() const { return imu_.firstInterval(); }
  /// Fraction of the IMU file read so far, [0, 1] (-1 when its size is unknown, e.g. stdin).
  double fractionRead() const;
  const ImuCsvStream& imu() const { return imu_; }
  const LengthsCsvStream& commanded() const { return commanded_; }

 private:
  ImuCsvStream imu_;
  LengthsCsvStream encoders_, commanded_;
  std::unique_ptr<PoseCsvStream> truth_;
  int64_t rows_ = 0;
};

/// A recorded experiment for `estimate`: the joined files, with the commanded lengths turned
/// into poses (fusion::CommandedPoses: FK seeded by the previous pose, home first; a row
/// that reaches no pose is an InputError at its line) and the record's rate from its first
/// interval (later gaps are the corrector's TimeGap status). Reads the first two rows on
/// construction (an InputError when there are fewer).
class RecordedExperimentReader {
 public:
  RecordedExperimentReader(const Geometry& geometry, const std::string& imu, const std::string& encoders,
                           const std::string& commanded, const std::string& truth = "");
  bool next(RecordRow* row);
  double rateHz() const { return rate_hz_; }
  bool hasTruth() const { return files_.hasTruth(); }
  double fractionRead() const { return files_.fractionRead(); }

 private:
  JoinedRecordReader files_;
  fusion::CommandedPoses commanded_;
  RecordRow first_[2];
  int pending_ = 0;
  double rate_hz_ = 0.0;
};

}  // namespace hexapose::io
