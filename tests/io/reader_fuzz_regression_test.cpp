// Regression tests for the inputs the fuzz targets of tests/fuzz found: each test holds the
// input that crashed (or misbehaved in) a reader and checks the one-line InputError that
// names the file instead.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "hexapose/io/errors.hpp"
#include "hexapose/io/peer_nga.hpp"

namespace {
using namespace hexapose;

std::string writeFile(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "hexapose-io-regression";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// Returns the InputError message (fails the test when none, or another exception, is thrown).
template <class Read>
std::string inputError(Read&& read) {
  try {
    read();
  } catch (const io::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return {};
}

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

}  // namespace
