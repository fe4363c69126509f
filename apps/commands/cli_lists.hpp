#pragma once
/// Comma lists on the command line (`--solvers a,b`, `--ablate x,y`, `--window T0,T1`): one
/// parser for every subcommand.
#include <cmath>
#include <cstdlib>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hexapose/core/enum_table.hpp"
#include "hexapose/io/errors.hpp"

namespace hexapose::apps {

/// The enumerator a flag names, from the enum's one table (enum_table.hpp); anything else is
/// an InputError naming the flag, what it got and the names allowed.
template <NamedEnum E>
E parseFlag(const std::string& flag, const std::string& text) {
  if (const auto value = parseEnum<E>(text)) return *value;
  throw io::InputError(flag + ": expected one of " + enumChoices<E>() + ", got '" + text + "'");
}

/// The items of a comma-separated list, blanks around each trimmed, empty items dropped.
inline std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  size_t begin = 0;
  while (begin <= text.size()) {
    size_t end = text.find(',', begin);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(begin, end - begin);
    const auto b = item.find_first_not_of(" \t");
    if (b != std::string::npos) out.push_back(item.substr(b, item.find_last_not_of(" \t") - b + 1));
    begin = end + 1;
  }
  return out;
}

/// "a, b, c" from a table of names (for help texts and error messages).
inline std::string joinNames(std::span<const char* const> names) {
  std::string s;
  for (const char* n : names) s += (s.empty() ? "" : ", ") + std::string(n);
  return s;
}

/// Exactly two finite numbers "A,B"; nullopt otherwise.
inline std::optional<std::pair<double, double>> parseNumberPair(const std::string& text) {
  const auto comma = text.find(',');
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos) return std::nullopt;
  const std::string a = text.substr(0, comma), b = text.substr(comma + 1);
  char* end = nullptr;
  const double x = std::strtod(a.c_str(), &end);
  if (a.empty() || *end != '\0') return std::nullopt;
  const double y = std::strtod(b.c_str(), &end);
  if (b.empty() || *end != '\0' || !std::isfinite(x) || !std::isfinite(y)) return std::nullopt;
  return std::make_pair(x, y);
}

}  // namespace hexapose::apps
