#include "hexapose/io/errors.hpp"

namespace hexapose::io {

void throwAt(const std::string& file, long line, const std::string& message) {
  if (line > 0) throw InputError(file + ":" + std::to_string(line) + ": " + message);
  throw InputError(file + ": " + message);
}

}  // namespace hexapose::io
