#pragma once
/// CSV reading and writing per docs/formats.md: one header line naming the
/// columns, `#` comment lines allowed before it, columns found by name, extra columns
/// ignored. Numbers are parsed with std::from_chars (no stream extraction), so a
/// 1 GB record streams at disk speed. Every error names the file and line.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hexapose::io {

/// Streaming reader: selects the named columns and yields them row by row, in the
/// order asked for. Rows must have exactly the header's column count; every selected
/// cell must be a finite number.
class CsvReader {
 public:
  /// Opens `path` ("-" is stdin) and reads the header. Throws InputError naming the
  /// file when it cannot be opened, is empty, or lacks one of `columns`.
  CsvReader(std::string path, std::vector<std::string> columns);
  ~CsvReader();
  CsvReader(const CsvReader&) = delete;
  CsvReader& operator=(const CsvReader&) = delete;

  /// Reads the next data row into `out` (size == columns.size()). Returns false at end
  /// of file. Throws InputError naming file and line on a malformed row.
  bool next(std::span<double> out);

  /// True when the header has a column of that name.
  bool hasColumn(std::string_view name) const;
  const std::vector<std::string>& header() const { return header_; }
  const std::string& path() const { return path_; }
  /// Line number (1-based) of the row last returned by next().
  long line() const { return line_; }
  /// Bytes of the file consumed so far (for progress reports).
  uint64_t bytesConsumed() const { return read_total_ - (end_ - begin_); }
  /// Size of the file in bytes; 0 when unknown (stdin, a pipe).
  uint64_t fileSize() const { return file_size_; }
  /// Fraction of the file consumed, [0, 1]; -1 when its size is unknown.
  double fractionRead() const {
    return file_size_ > 0 ? static_cast<double>(bytesConsumed()) / static_cast<double>(file_size_) : -1.0;
  }

 private:
  bool readLine(std::string_view* line);

  std::string path_;
  std::FILE* file_ = nullptr;
  bool owns_file_ = false;
  std::vector<char> buffer_;
  size_t begin_ = 0, end_ = 0;
  bool eof_ = false;
  std::string carry_;
  long line_ = 0;
  uint64_t read_total_ = 0, file_size_ = 0;
  std::vector<std::string> header_;
  std::vector<int> selected_;  // header index -> output slot, -1 if ignored
};

/// A whole table of selected columns, column-major: `columns[c][row]`.
struct CsvColumns {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  std::vector<long> lines;  ///< source line of each row, for later error messages
  size_t rows() const { return lines.size(); }
};

/// Reads all rows of the named columns. Throws InputError (file, line) on bad input and
/// when the file has no data row.
CsvColumns readCsvColumns(const std::string& path, const std::vector<std::string>& columns);

/// Checks that column `t` is strictly increasing; throws InputError naming the line.
void requireStrictlyIncreasingTime(const CsvColumns& table, size_t t_column, const std::string& path);

/// Buffered CSV writer ("-" is stdout). Doubles are written in the shortest form that
/// reads back exactly (std::to_chars).
class CsvWriter {
 public:
  CsvWriter(std::string path, const std::vector<std::string>& columns, const std::vector<std::string>& comments = {});
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  /// Appends one number to the current row.
  CsvWriter& operator<<(double value);
  /// Appends a text cell (no quoting: must not contain a comma or newline).
  CsvWriter& text(std::string_view value);
  /// Ends the row; throws InputError if the row has the wrong number of cells.
  void endRow();
  /// A `# text` comment line between rows (e.g. a trailer after the last row); the row in
  /// progress, if any, is dropped.
  void comment(std::string_view text);
  /// Writes what is buffered to the file now (rows already ended are then on disk).
  void flush();
  /// Flushes; throws InputError naming the file on a write error.
  void close();

 private:
  void cell(std::string_view s);
  void flushIfFull();

  std::string path_;
  std::FILE* file_ = nullptr;
  bool owns_file_ = false;
  size_t columns_ = 0;
  size_t in_row_ = 0;
  std::string buffer_;
};

}  // namespace hexapose::io
