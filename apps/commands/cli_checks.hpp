#pragma once
/// Checks of numeric flags for every subcommand: a value out of its range stops the command
/// with one line that names the flag and states the bound (`--rest: expected a duration [s]
/// > 0 and finite, got '0'`), through CLI11's ParseError (apps/hexapose.cpp: exit 2), instead
/// of the command silently using its default for 0 or a negative value, or a library's check
/// naming its own field. CLI::PositiveNumber and CLI::Range are not used: their messages spell
/// out the double's range and name no unit.
///
/// The text is checked before CLI11 converts it, so "2.5" passes a bound on an integer flag and
/// is then refused by the conversion ("Could not convert: --flag = 2.5"), also one line.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <limits>
#include <string>

#include "hexapose/io/errors.hpp"

namespace hexapose::apps {

namespace detail {

/// `least < x` (strict) or `least <= x`, `x < below` unless `below` is +infinity, and x finite
/// when `finite`; NaN never passes. The message: "expected WHAT RULE, got 'TEXT'".
inline CLI::Validator numberCheck(double least, bool strict, double below, bool finite, const char* what) {
  const auto number = [](double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", v);
    return std::string(text);
  };
  constexpr double inf = std::numeric_limits<double>::infinity();
  std::string rule;
  const auto add = [&rule](const std::string& part) { rule += (rule.empty() ? "" : " and ") + part; };
  if (least > -inf) add(std::string(strict ? "> " : ">= ") + number(least));
  if (below < inf) add("< " + number(below));
  if (finite && !(least > -inf && below < inf)) add(rule.empty() ? "that is finite" : "finite");  // two bounds say it
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(text.c_str(), &end);
        const bool ok = end != text.c_str() && *end == '\0' && (strict ? x > least : x >= least) &&
                        (below == inf || x < below) && (!finite || std::isfinite(x));
        return ok ? std::string() : "expected " + std::string(what) + " " + rule + ", got '" + text + "'";
      },
      rule);
}

}  // namespace detail

/// A flag's value `> least` (strict) or `>= least`; +infinity passes (for a limit where it
/// means "none"). `what` names the quantity with its unit: "a spacing [s]", "an integer".
inline CLI::Validator bound(double least, bool strict, const char* what) {
  return detail::numberCheck(least, strict, std::numeric_limits<double>::infinity(), false, what);
}

/// As bound, and finite: a duration, a rate, a sigma, a gain, a physical limit.
inline CLI::Validator finiteBound(double least, bool strict, const char* what) {
  return detail::numberCheck(least, strict, std::numeric_limits<double>::infinity(), true, what);
}

/// A finite value `> least` (strict) or `>= least`, and `< below`.
inline CLI::Validator finiteRange(double least, bool strict, double below, const char* what) {
  return detail::numberCheck(least, strict, below, true, what);
}

/// Any finite number (a clock offset, where a negative value can be meant).
inline CLI::Validator finiteNumber(const char* what) {
  return detail::numberCheck(-std::numeric_limits<double>::infinity(), false, std::numeric_limits<double>::infinity(),
                             true, what);
}

/// For a flag that the run would silently ignore: io::InputError "FLAG: WHY" naming the first
/// of `flags` given on the command line, when `used` is false. Call it in the runner (after the
/// parse), where the other flags' values say whether it is used.
inline void refuseUnused(std::initializer_list<const CLI::Option*> flags, bool used, const std::string& why) {
  if (used) return;
  for (const CLI::Option* flag : flags) {
    if (flag->count() > 0) throw io::InputError(flag->get_name() + ": " + why);
  }
}

}  // namespace hexapose::apps
