#pragma once
/// Checks of an Options struct's fields, for its isValid(std::string* why) (house style:
/// Options are plain structs with defaults and an isValid check, as Ceres' Solver::Options).
/// A failed check writes one line naming the field, the rule and the value it got,
///   "strut_gate_chi2: must be finite and > 0, got -1",
/// to *why (when why is not null) and returns false, so a check reads
///   if (!checkPositive(why, "strut_gate_chi2", strut_gate_chi2)) return false;
/// A nested struct's reason gets the member's name in front (checkNested: "ekf.gate_chi2: ...").
/// Inside isValid, the macros below check a member and name it by its own spelling (as Ceres'
/// OPTION_GT), so a name cannot drift from its field:
///   return HEXAPOSE_OPTION_POSITIVE(sample_period) && HEXAPOSE_OPTION_AT_LEAST(nis_window, 1);
/// Constructors that take Options call requireValid, which throws std::invalid_argument with
/// the struct's name in front ("CorrectorOptions.ekf.gate_chi2: must be finite and > 0, got 0").
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace hexapose {

namespace detail {
inline bool optionFailed(std::string* why, const char* name, const char* rule, double value) {
  if (why != nullptr) {
    char got[32];
    std::snprintf(got, sizeof got, "%g", value);
    *why = std::string(name) + ": must be " + rule + ", got " + got;
  }
  return false;
}
}  // namespace detail

/// value finite.
inline bool checkFinite(std::string* why, const char* name, double value) {
  return std::isfinite(value) || detail::optionFailed(why, name, "finite", value);
}

/// value finite and > 0.
inline bool checkPositive(std::string* why, const char* name, double value) {
  return (std::isfinite(value) && value > 0.0) || detail::optionFailed(why, name, "finite and > 0", value);
}

/// value finite and >= 0.
inline bool checkNonNegative(std::string* why, const char* name, double value) {
  return (std::isfinite(value) && value >= 0.0) || detail::optionFailed(why, name, "finite and >= 0", value);
}

/// value in [lo, hi) (`rule` says so in the message, e.g. "in [0, 0.1) s").
inline bool checkInRange(std::string* why, const char* name, double value, double lo, double hi, const char* rule) {
  return (value >= lo && value < hi) || detail::optionFailed(why, name, rule, value);
}

/// An integer option at least `min`.
inline bool checkAtLeast(std::string* why, const char* name, int value, int min) {
  if (value >= min) return true;
  const std::string rule = ">= " + std::to_string(min);
  return detail::optionFailed(why, name, rule.c_str(), value);
}

/// `valid` is a nested struct's isValid(why): its reason gets `member.` in front.
inline bool checkNested(std::string* why, const char* member, bool valid) {
  if (!valid && why != nullptr) *why = std::string(member) + "." + *why;
  return valid;
}

/// For a constructor: throws std::invalid_argument("<type>.<why>") unless options.isValid(&why).
template <class Options>
void requireValid(const Options& options, const char* type) {
  std::string why;
  if (!options.isValid(&why)) throw std::invalid_argument(std::string(type) + "." + why);
}

}  // namespace hexapose

// In a member isValid(std::string* why): check the member `field`, named as spelled.
#define HEXAPOSE_OPTION_FINITE(field) ::hexapose::checkFinite(why, #field, field)
#define HEXAPOSE_OPTION_POSITIVE(field) ::hexapose::checkPositive(why, #field, field)
#define HEXAPOSE_OPTION_NON_NEGATIVE(field) ::hexapose::checkNonNegative(why, #field, field)
#define HEXAPOSE_OPTION_AT_LEAST(field, min) ::hexapose::checkAtLeast(why, #field, field, min)
#define HEXAPOSE_OPTION_IN_RANGE(field, lo, hi, rule) ::hexapose::checkInRange(why, #field, field, lo, hi, rule)
/// A nested Options member: its own isValid, its reason prefixed by `member.`.
#define HEXAPOSE_OPTION_NESTED(member) ::hexapose::checkNested(why, #member, (member).isValid(why))
