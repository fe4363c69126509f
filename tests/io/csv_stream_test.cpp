// The streaming readers (hexapose/io/csv_stream.hpp): every error found on the row where it
// happens, naming file:line (the streamed estimate over them: tests/experiments).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "hexapose/io/csv.hpp"
#include "hexapose/io/csv_stream.hpp"
#include "hexapose/io/errors.hpp"
#include "scratch_files.hpp"

namespace hexapose {
namespace {

const std::string kScratch = "hexapose-csv-stream-test";
std::string writeFile(const std::string& name, const std::string& text) {
  return test::writeScratchFile(kScratch, name, text);
}
using test::inputError;

std::string lengthRows(int n, double t0 = 0.0) {
  std::string text = "t,l1,l2,l3,l4,l5,l6\n";
  for (int k = 0; k < n; ++k) text += std::to_string(t0 + 0.001 * k) + ",1,1,1,1,1,1\n";
  return text;
}

std::string imuRows(int n) {
  std::string text = "# a comment\nt,ax,ay,az,wx,wy,wz\n";
  for (int k = 0; k < n; ++k) text += std::to_string(0.001 * k) + ",0,0,9.8,0,0,0\n";
  return text;
}

int64_t readAll(io::LengthsCsvStream& in) {
  double t;
  StrutLengths l;
  int64_t n = 0;
  while (in.next(&t, &l)) ++n;
  return n;
}

TEST(CsvStream, ReadsRowByRowAndCountsLines) {
  io::LengthsCsvStream in(writeFile("ok.csv", "# c\n" + lengthRows(5)));
  EXPECT_EQ(readAll(in), 5);
  EXPECT_EQ(in.line(), 7);  // comment, header, five rows
}

TEST(CsvStream, EachRowErrorNamesItsLine) {
  std::string bad = lengthRows(10);
  const auto replaceRow = [&](int row, const std::string& with) {  // row: 0-based data row (line row + 2)
    std::string text = bad;
    size_t begin = 0;
    for (int i = 0; i <= row; ++i) begin = text.find('\n', begin) + 1;
    text.replace(begin, text.find('\n', begin) - begin, with);
    return text;
  };
  struct Case {
    std::string text, expected;
  } cases[] = {
      {replaceRow(6, "0.006,1,1,x,1,1,1"), "f.csv:8: column 'l3': expected a number, found 'x'"},
      {replaceRow(6, "0.006,1,1,nan,1,1,1"), "f.csv:8: column 'l3': non-finite value 'nan'"},
      {replaceRow(6, "0.006,1,1,1,1,1"), "f.csv:8: expected 7 columns as in the header, found 6"},
      {replaceRow(6, "0.001,1,1,1,1,1,1"), "f.csv:8: time 't' must increase strictly, but 0.001000 is before"},
      {replaceRow(6, "0.006,1,1,1,0,1,1"), "f.csv:8: l4 must be a positive length in m"},
  };
  for (const Case& c : cases) {
    const std::string path = writeFile("f.csv", c.text);
    const std::string message = inputError([&] {
      io::LengthsCsvStream in(path);
      readAll(in);
    });
    EXPECT_NE(message.find(c.expected), std::string::npos) << message;
  }
  const std::string gap = writeFile("gap.csv", replaceRow(6, "0.0095,1,1,1,1,1,1"));
  const std::string message = inputError([&] {
    io::LengthsCsvStream in(gap, 1.5);
    readAll(in);
  });
  EXPECT_NE(message.find("gap.csv:8: a gap in the sampling"), std::string::npos) << message;
}

TEST(CsvStream, JoinedFilesMismatchIsFoundWhereItHappens) {
  const std::string imu = writeFile("imu.csv", imuRows(20));
  const std::string ok = writeFile("l.csv", lengthRows(20));
  const std::string shorter = writeFile("short.csv", lengthRows(12));
  const std::string longer = writeFile("long.csv", lengthRows(21));
  std::string shifted_text = lengthRows(20);
  shifted_text.replace(shifted_text.find("\n0.005000,"), 10, "\n0.005500,");
  const std::string shifted = writeFile("shifted.csv", shifted_text);
  const auto walk = [&](const std::string& encoders) {
    io::JoinedRecordReader files(imu, encoders, ok);
    io::RecordRow row;
    while (files.next(&row)) {
    }
  };
  walk(ok);
  std::string m = inputError([&] { walk(shorter); });
  EXPECT_NE(m.find("imu.csv:15: a data row beyond the 12 data rows of " + shorter), std::string::npos) << m;
  m = inputError([&] { walk(longer); });
  EXPECT_NE(m.find("long.csv:22: a data row beyond the 20 data rows of " + imu), std::string::npos) << m;
  m = inputError([&] { walk(shifted); });
  EXPECT_NE(m.find("shifted.csv:7: t = 0.005500 but row 6 of " + imu), std::string::npos) << m;
  EXPECT_NE(m.find("must be sampled at the same times"), std::string::npos) << m;
}

}  // namespace
}  // namespace hexapose
