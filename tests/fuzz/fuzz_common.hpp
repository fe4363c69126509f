#pragma once
// Shared by the libFuzzer targets of tests/fuzz: the readers take paths, so each input is
// written to a file in a per-process temporary directory (tmpfs when /dev/shm exists).
// A reader may reject its input only with io::InputError naming the file; any other
// exception escapes LLVMFuzzerTestOneInput and libFuzzer reports it as a crash, as it
// reports every sanitizer finding, leak and timeout.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "hexapose/io/errors.hpp"

namespace hexapose::fuzz {

/// The per-process scratch directory (created on first use).
inline const std::filesystem::path& scratchDir() {
  static const std::filesystem::path dir = [] {
    const char* base = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp";
    std::string pattern = std::string(base) + "/hexapose-fuzz-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) std::abort();
    return std::filesystem::path(pattern);
  }();
  static const bool cleanup = [] {  // removed at a normal exit (a crash keeps it for a look)
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);
    });
    return true;
  }();
  (void)cleanup;
  return dir;
}

/// Writes `data` to `relative` under the scratch directory and returns its path.
inline std::string writeInput(const uint8_t* data, size_t size, const std::string& relative) {
  const std::filesystem::path path = scratchDir() / relative;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path.string();
}

/// Runs `read`; an InputError is the expected rejection of bad input, but its message must
/// name the file it is about (the one-line rule of apps/io). `name_must_match` is false for
/// files that name other files (a scenario's sensor), whose errors name those instead.
template <class Read>
void expectOnlyInputErrors(const std::string& path, Read&& read, bool name_must_match = true) {
  try {
    read();
  } catch (const io::InputError& e) {
    if (name_must_match && std::string(e.what()).find(path) == std::string::npos) {
      std::fprintf(stderr, "InputError does not name the file %s: %s\n", path.c_str(), e.what());
      std::abort();
    }
  }
}

}  // namespace hexapose::fuzz
