#pragma once
/// Errors of the third tier (bad files and flags): thrown at the edges only, caught in
/// `main`, printed as one line naming the file, line or key. Library math never throws.
#include <stdexcept>
#include <string>

namespace hexapose::io {

/// A bad input file or flag. `what()` is the whole one-line message, already naming
/// the file and line (`file:line: ...`) or key (`file: key 'a.b': ...`).
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

/// `file:line: message` (line omitted when 0).
[[noreturn]] void throwAt(const std::string& file, long line, const std::string& message);

}  // namespace hexapose::io
