#pragma once
/// Tier 1 of the house's errors: a programmer error (a broken precondition, an Options struct
/// that fails isValid handed to a constructor) stops the program with one line naming the
/// file, line, the condition and why. Active in every build type: these checks guard
/// construction and set-up, never the 1 kHz path, so they cost nothing where timing matters.
/// Numerical outcomes are statuses (enum_table.hpp) and bad files are exceptions at the edges;
/// neither goes through here.
#include <cstdio>
#include <cstdlib>
#include <string>

namespace hexapose::detail {

[[noreturn]] inline void ensureFailed(const char* file, int line, const char* condition,
                                      const std::string& message) noexcept {
  std::fprintf(stderr, "%s:%d: hexapose: precondition '%s' failed: %s\n", file, line, condition, message.c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace hexapose::detail

/// HEXAPOSE_ENSURE(condition, message): aborts with file:line, the condition and `message`
/// (anything a std::string is built from) when `condition` is false.
#define HEXAPOSE_ENSURE(condition, message)                                                        \
  do {                                                                                             \
    if (!(condition)) ::hexapose::detail::ensureFailed(__FILE__, __LINE__, #condition, (message)); \
  } while (false)

/// HEXAPOSE_ENSURE_VALID(options): aborts naming the options' type and what isValid(&why) said.
#define HEXAPOSE_ENSURE_VALID(options)                                                                   \
  do {                                                                                                   \
    std::string hexapose_ensure_why_;                                                                    \
    if (!(options).isValid(&hexapose_ensure_why_))                                                       \
      ::hexapose::detail::ensureFailed(__FILE__, __LINE__, #options ".isValid()", hexapose_ensure_why_); \
  } while (false)
