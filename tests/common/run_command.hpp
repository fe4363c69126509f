#pragma once
/// Runs a shell command line for CLI tests and captures its exit code and output.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace hexapose::test {

struct CommandResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr interleaved
};

inline CommandResult runCommand(const std::string& command_line) {
  CommandResult result;
  std::FILE* pipe = popen((command_line + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

inline void writeFile(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

inline std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Empty when `r` is bad input as every subcommand reports it (subcommand.hpp): exit 2, exactly
/// one line, "hexapose SUBCOMMAND: error: " and `expected` in it; else what is not so, with the
/// output (for the table-driven bad-flag tests of tests/apps).
inline std::string oneLineErrorMismatch(const CommandResult& r, const std::string& subcommand,
                                        const std::string& expected) {
  std::string why;
  if (r.exit_code != 2) why += "exit " + std::to_string(r.exit_code) + ", not 2; ";
  if (r.output.find("hexapose " + subcommand + ": error: ") == std::string::npos)
    why += "no 'hexapose " + subcommand + ": error: '; ";
  if (r.output.find(expected) == std::string::npos) why += "no '" + expected + "'; ";
  size_t lines = 0;
  for (char c : r.output) lines += c == '\n';
  if (lines != 1) why += std::to_string(lines) + " lines, not 1; ";
  return why.empty() ? why : why + "output: " + r.output;
}

/// A fresh scratch directory under the build tree's temp area.
inline std::string scratchDir(const std::string& name) {
  const std::string dir = std::string("/tmp/hexapose-test-") + name + "-" + std::to_string(::getpid());
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  return dir;
}

}  // namespace hexapose::test
