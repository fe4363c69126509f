// Regression tests for the inputs the fuzz targets of tests/fuzz found: each test holds the
// input that crashed (or misbehaved in) a reader and checks the one-line InputError that
// names the file instead.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "hexapose/io/csv.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "hexapose/io/machine_yaml.hpp"
#include "hexapose/io/peer_nga.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/io/yaml.hpp"
#include "scratch_files.hpp"

namespace {
using namespace hexapose;

const std::string kScratch = "hexapose-io-regression";
std::string writeFile(const std::string& name, const std::string& text) {
  return test::writeScratchFile(kScratch, name, text);
}
using test::inputError;

// fuzz_peer_nga: a header claiming 10^12 samples made the reader reserve 8 TB up front
// (AddressSanitizer: allocation-size-too-big; std::bad_alloc in a release build, a message
// that names no file).
TEST(PeerNgaRegression, HugeNptsIsCountedNotReserved) {
  const std::string path = writeFile("huge-npts.AT2", "a\nb\nc\nNPTS= 999999999999, DT= .01 SEC\n 1.0\n");
  const std::string message = inputError([&] { io::loadPeerRecord(path); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("NPTS = 999999999999 but the file has 1"), std::string::npos) << message;
}

// fuzz_peer_nga: DT = 1e999 parsed as +inf and passed the `DT > 0` check.
TEST(PeerNgaRegression, InfiniteDtIsRejected) {
  const std::string path = writeFile("inf-dt.AT2", "a\nb\nc\nNPTS= 1, DT= 1e999 SEC\n 1.0\n");
  const std::string message = inputError([&] { io::loadPeerRecord(path); });
  EXPECT_NE(message.find(path + ":4:"), std::string::npos) << message;
  EXPECT_NE(message.find("DT finite"), std::string::npos) << message;
}

// fuzz_yaml_machine (every YAML reader): a flow list used as a map key made allowKeys throw
// YAML::TypedBadConversion, which named no file.
TEST(YamlRegression, AListAsAKeyIsAnInputError) {
  const std::string text = "accel_bias: {value: [0, 0, 0],[1e-3, 1e-3, 1e-3], unit: \"rad\"}\n";
  const std::string message = inputError([&] {
    io::YamlView::loadString(text, "machine.yaml")["accel_bias"].allowKeys({"value", "sigma", "unit"});
  });
  EXPECT_NE(message.find("machine.yaml:1: key 'accel_bias': expected a text key"), std::string::npos) << message;
  const std::string path = writeFile("list-key.yaml", "name: x\n[1, 2]: 3\n");
  const std::string geometry = inputError([&] { io::loadGeometry(path); });
  EXPECT_NE(geometry.find(path), std::string::npos) << geometry;
}

// fuzz_yaml_machine: the machine file's own top-level key check read every key as text, so a
// list as a key threw yaml-cpp's bare TypedBadConversion, naming no file.
TEST(YamlRegression, AListAsAMachineFileKeyIsAnInputError) {
  const std::string path = writeFile("list-key-machine.yaml", "format: hexapose-machine-1\n[1, 2]: 3\n");
  const std::string message = inputError([&] { io::loadMachine(path); });
  EXPECT_NE(message.find(path + ":2:"), std::string::npos) << message;
  EXPECT_NE(message.find("expected a text key"), std::string::npos) << message;
}

// fuzz_yaml_scenario: `sensor: ..` resolves to a directory, which yaml-cpp opens and then
// fails to read with std::ios_base::failure, a message naming no file, leaking its 2 kB
// stream buffer (LeakSanitizer fails this test program under the ASan build if it returns).
TEST(YamlRegression, ADirectoryIsAnInputError) {
  const std::string dir = (std::filesystem::temp_directory_path() / "hexapose-io-regression").string();
  std::filesystem::create_directories(dir);
  const std::string message = inputError([&] { io::loadGeometry(dir); });
  EXPECT_NE(message.find(dir + ": cannot read"), std::string::npos) << message;
}

// fuzz_yaml_scenario: a sensor or geometry name longer than the file system allows (NAME_MAX)
// made std::filesystem::exists throw filesystem_error (std::terminate in the fuzzer).
TEST(YamlRegression, ANameTooLongIsAnInputError) {
  const std::string path =
      writeFile("long-name.yaml", "name: x\nkind: hexapod\nsensor: ../" + std::string(300, 'a') + ".yaml\n");
  const std::string message = inputError([&] { io::loadScenario(path); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("cannot be looked up: File name too long"), std::string::npos) << message;
}

int openDescriptors() {
  int n = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) ++n;
  return n;
}

// fuzz_csv_position (every CSV reader): a file the CsvReader constructor rejected (no header,
// a missing or repeated column) kept its descriptor open, since a throwing constructor runs no
// destructor; the fuzzer died of EMFILE after ~26 000 such inputs.
TEST(CsvRegression, RejectedFilesAreClosed) {
  const std::string empty = writeFile("empty.csv", ".\r\r\r\n");
  const std::string missing = writeFile("missing.csv", "t,y\n0,1\n");
  const int before = openDescriptors();
  for (int i = 0; i < 200; ++i) {
    EXPECT_FALSE(inputError([&] { io::readCsvColumns(empty, {"t", "x"}); }).empty());
    EXPECT_FALSE(inputError([&] { io::readCsvColumns(missing, {"t", "x"}); }).empty());
  }
  EXPECT_EQ(openDescriptors(), before);
}

// The CSV buffer is sized to a small file now (it was 4 MiB per open). Rows must still come
// out whole across buffer refills: a file just over 4 kB, and one over the 4 MiB chunk.
TEST(CsvRegression, RowsSurviveBufferRefills) {
  for (const int rows : {400, 300000}) {
    std::string text = "# comment\nt,x\n";
    for (int i = 0; i < rows; ++i) text += std::to_string(i) + "," + std::to_string(0.001 * i) + "\n";
    const std::string path = writeFile("refill-" + std::to_string(rows) + ".csv", text);
    ASSERT_GT(text.size(), rows == 400 ? size_t{4096} : size_t{1} << 22);
    const io::CsvColumns c = io::readCsvColumns(path, {"t", "x"});
    ASSERT_EQ(c.rows(), static_cast<size_t>(rows));
    for (int i = 0; i < rows; i += 997) {
      EXPECT_EQ(c.columns[0][i], i);
      EXPECT_EQ(c.columns[1][i], std::stod(std::to_string(0.001 * i)));
      EXPECT_EQ(c.lines[i], i + 3);
    }
    EXPECT_EQ(c.columns[0].back(), rows - 1);
  }
}

}  // namespace
