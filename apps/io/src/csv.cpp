#include "hexapose/io/csv.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>

#include "hexapose/io/errors.hpp"

namespace hexapose::io {
namespace {

constexpr size_t kReadChunk = size_t{1} << 22;  // 4 MiB

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

bool parseDouble(std::string_view s, double* value) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *value);
  return ec == std::errc() && ptr == s.data() + s.size();
}

}  // namespace

CsvReader::CsvReader(std::string path, std::vector<std::string> columns) : path_(std::move(path)) {
  if (path_ == "-") {
    file_ = stdin;
  } else {
    file_ = std::fopen(path_.c_str(), "rb");
    if (file_ == nullptr) throwAt(path_, 0, std::string("cannot open: ") + std::strerror(errno));
    owns_file_ = true;
  }
  // A constructor that throws runs no destructor: close the file here, or every rejected
  // file leaks its descriptor (found by tests/fuzz: EMFILE after ~26 000 bad inputs).
  struct CloseOnThrow {
    std::FILE*& file;
    bool owns;
    bool done = false;
    ~CloseOnThrow() {
      if (!done && owns && file != nullptr) std::fclose(file);
      if (!done) file = nullptr;
    }
  } guard{file_, owns_file_};
  // A small file gets a buffer of its own size, not the 4 MiB chunk.
  size_t chunk = kReadChunk;
  struct stat st;
  if (fstat(fileno(file_), &st) == 0 && S_ISREG(st.st_mode) && st.st_size >= 0) {
    chunk = std::clamp(static_cast<size_t>(st.st_size) + 1, size_t{4096}, kReadChunk);
    file_size_ = static_cast<uint64_t>(st.st_size);
  }
  buffer_.resize(chunk);
  std::string_view line;
  while (true) {
    if (!readLine(&line)) throwAt(path_, line_, "empty file: expected a header line naming the columns");
    std::string_view t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    break;
  }
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    header_.emplace_back(
        trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  selected_.assign(header_.size(), -1);
  for (size_t c = 0; c < columns.size(); ++c) {
    bool found = false;
    for (size_t h = 0; h < header_.size(); ++h) {
      if (header_[h] == columns[c]) {
        if (found) throwAt(path_, line_, "column '" + columns[c] + "' appears twice in the header");
        selected_[h] = static_cast<int>(c);
        found = true;
      }
    }
    if (!found) {
      std::string expected;
      for (const auto& name : columns) expected += (expected.empty() ? "" : ", ") + name;
      throwAt(path_, line_, "missing column '" + columns[c] + "' (expected columns: " + expected + ")");
    }
  }
  guard.done = true;
}

CsvReader::~CsvReader() {
  if (owns_file_ && file_ != nullptr) std::fclose(file_);
}

bool CsvReader::hasColumn(std::string_view name) const {
  for (const auto& h : header_)
    if (h == name) return true;
  return false;
}

bool CsvReader::readLine(std::string_view* line) {
  carry_.clear();
  while (true) {
    if (begin_ < end_) {
      const char* start = buffer_.data() + begin_;
      const void* nl = std::memchr(start, '\n', end_ - begin_);
      if (nl != nullptr) {
        const size_t n = static_cast<const char*>(nl) - start;
        begin_ += n + 1;
        ++line_;
        if (carry_.empty()) {
          *line = std::string_view(start, n);
        } else {
          carry_.append(start, n);
          *line = carry_;
        }
        return true;
      }
      carry_.append(start, end_ - begin_);
      begin_ = end_;
    }
    if (eof_) {
      if (carry_.empty()) return false;
      ++line_;
      *line = carry_;
      return true;
    }
    const size_t got = std::fread(buffer_.data(), 1, buffer_.size(), file_);
    if (got < buffer_.size()) {
      if (std::ferror(file_)) throwAt(path_, line_, "read error");
      eof_ = true;
    }
    begin_ = 0;
    end_ = got;
    read_total_ += got;
  }
}

bool CsvReader::next(std::span<double> out) {
  std::string_view line;
  while (true) {
    if (!readLine(&line)) return false;
    std::string_view t = trim(line);
    if (t.empty()) continue;  // blank lines (e.g. a trailing one) carry no data
    if (t.front() == '#') continue;
    break;
  }
  size_t start = 0;
  size_t column = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    const std::string_view cell =
        line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    if (column >= header_.size()) {
      throwAt(path_, line_, "expected " + std::to_string(header_.size()) + " columns as in the header, found more");
    }
    const int slot = selected_[column];
    if (slot >= 0) {
      double value;
      if (!parseDouble(cell, &value)) {
        throwAt(path_, line_,
                "column '" + header_[column] + "': expected a number, found '" + std::string(trim(cell)) + "'");
      }
      if (!std::isfinite(value)) {
        throwAt(path_, line_, "column '" + header_[column] + "': non-finite value '" + std::string(trim(cell)) + "'");
      }
      out[static_cast<size_t>(slot)] = value;
    }
    ++column;
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (column != header_.size()) {
    throwAt(
        path_, line_,
        "expected " + std::to_string(header_.size()) + " columns as in the header, found " + std::to_string(column));
  }
  return true;
}

CsvColumns readCsvColumns(const std::string& path, const std::vector<std::string>& columns) {
  CsvReader reader(path, columns);
  CsvColumns table;
  table.names = columns;
  table.columns.resize(columns.size());
  std::vector<double> row(columns.size());
  while (reader.next(row)) {
    for (size_t c = 0; c < columns.size(); ++c) table.columns[c].push_back(row[c]);
    table.lines.push_back(reader.line());
  }
  if (table.rows() == 0) throwAt(path, reader.line(), "no data rows after the header");
  return table;
}

void requireStrictlyIncreasingTime(const CsvColumns& table, size_t t_column, const std::string& path) {
  const auto& t = table.columns.at(t_column);
  for (size_t i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1])) {
      throwAt(path, table.lines[i],
              std::string("time '") + table.names[t_column] + "' must increase strictly, but " + std::to_string(t[i]) +
                  (t[i] == t[i - 1] ? " repeats the previous row" : " is before the previous row's ") +
                  (t[i] == t[i - 1] ? std::string() : std::to_string(t[i - 1])));
    }
  }
}

CsvWriter::CsvWriter(std::string path, const std::vector<std::string>& columns,
                     const std::vector<std::string>& comments)
    : path_(std::move(path)), columns_(columns.size()) {
  if (path_ == "-") {
    file_ = stdout;
  } else {
    file_ = std::fopen(path_.c_str(), "wb");
    if (file_ == nullptr) throwAt(path_, 0, std::string("cannot write: ") + std::strerror(errno));
    owns_file_ = true;
  }
  buffer_.reserve(kReadChunk + 4096);
  for (const auto& c : comments) buffer_ += "# " + c + "\n";
  for (size_t i = 0; i < columns.size(); ++i) {
    if (i) buffer_ += ',';
    buffer_ += columns[i];
  }
  buffer_ += '\n';
}

CsvWriter::~CsvWriter() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; close() explicitly to see write errors.
  }
}

void CsvWriter::cell(std::string_view s) {
  if (in_row_ > 0) buffer_ += ',';
  buffer_.append(s);
  ++in_row_;
}

CsvWriter& CsvWriter::operator<<(double value) {
  char text[32];
  const auto [ptr, ec] = std::to_chars(text, text + sizeof text, value);
  cell(std::string_view(text, ec == std::errc() ? static_cast<size_t>(ptr - text) : 0));
  return *this;
}

CsvWriter& CsvWriter::text(std::string_view value) {
  cell(value);
  return *this;
}

void CsvWriter::endRow() {
  if (in_row_ != columns_) {
    throwAt(path_, 0,
            "internal: row with " + std::to_string(in_row_) + " cells, header has " + std::to_string(columns_));
  }
  buffer_ += '\n';
  in_row_ = 0;
  flushIfFull();
}

void CsvWriter::comment(std::string_view text) {
  if (in_row_ > 0) {
    buffer_.resize(buffer_.rfind('\n') + 1);
    in_row_ = 0;
  }
  buffer_ += "# ";
  buffer_.append(text);
  buffer_ += '\n';
  flushIfFull();
}

void CsvWriter::flush() {
  if (file_ == nullptr) return;
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size() || std::fflush(file_) != 0) {
    throwAt(path_, 0, "write error");
  }
  buffer_.clear();
}

void CsvWriter::flushIfFull() {
  if (buffer_.size() < kReadChunk) return;
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) throwAt(path_, 0, "write error");
  buffer_.clear();
}

void CsvWriter::close() {
  if (file_ == nullptr) return;
  std::FILE* f = file_;
  file_ = nullptr;
  const bool ok = std::fwrite(buffer_.data(), 1, buffer_.size(), f) == buffer_.size() && std::fflush(f) == 0;
  buffer_.clear();
  const bool closed = owns_file_ ? std::fclose(f) == 0 : true;
  if (!ok || !closed) throwAt(path_, 0, "write error");
}

}  // namespace hexapose::io
