#pragma once
/// Scratch files for the tests that read and write CSV/YAML, and the message of the
/// io::InputError a bad file must raise. Each test program keeps its files in a folder of its
/// own under the temp directory (so parallel ctest runs do not meet).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "hexapose/io/errors.hpp"

namespace hexapose::test {

/// `<temp>/<folder>/<name>`, the folder created.
inline std::string scratchPath(const std::string& folder, const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / folder;
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

/// Writes `text` to scratchPath(folder, name) byte for byte; returns the path.
inline std::string writeScratchFile(const std::string& folder, const std::string& name, const std::string& text) {
  const std::string path = scratchPath(folder, name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

inline std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The message of the io::InputError `read()` throws; a test failure when it throws none.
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

}  // namespace hexapose::test
