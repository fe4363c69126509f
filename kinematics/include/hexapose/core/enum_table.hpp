#pragma once
/// One outcome vocabulary (issue 13): every enum of hexapose is defined once, next to one
/// table of its names, and toString, parsing, CLI help and YAML errors all come from it.
///
/// Spelling: snake_case (`max_iterations`, `imu_only`, `too_few_points`), the spelling of most
/// of the code's enums and of every status docs/formats.md documents. A spelling that changed
/// keeps the old one as `alias`, accepted when parsing and never written.
///
/// Declaring an enum's table, in the enum's own namespace (found by argument-dependent lookup):
///
///     enum class FkStatus { Converged, MaxIterations };
///     inline constexpr EnumName<FkStatus> kFkStatusNames[] = {
///         {FkStatus::Converged, "converged"}, {FkStatus::MaxIterations, "max_iterations"}};
///     HEXAPOSE_ENUM_TABLE(FkStatus, kFkStatusNames, MaxIterations);
///
/// The entries are in the order of the enumerators, starting at 0 (checked at compile time by
/// HEXAPOSE_ENUM_TABLE), so a name is found by indexing and an EnumArray is indexed by
/// the enum itself. toString is constexpr, noexcept and allocation-free (fit for the 1 kHz
/// path); parseEnum and enumChoices are for the edges.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

namespace hexapose {

template <class E>
struct EnumName {
  E value;
  const char* name;             ///< the one spelling, written everywhere
  const char* alias = nullptr;  ///< an older spelling, accepted by parseEnum only
  const char* help = nullptr;   ///< what it means, for CLI help (enumHelp); optional
};

/// An enum with a table: `enumNames(E{})` finds it.
template <class E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) {
  enumNames(e)[0].name;
};

/// Number of enumerators of E (the size of its table).
template <NamedEnum E>
inline constexpr std::size_t kEnumCount = std::extent_v<std::remove_cvref_t<decltype(enumNames(E{}))>>;

/// True when entry i of the table holds enumerator i and every name is set.
template <NamedEnum E>
constexpr bool isDenseTable() {
  const auto& table = enumNames(E{});
  for (std::size_t i = 0; i < kEnumCount<E>; ++i) {
    if (static_cast<std::size_t>(table[i].value) != i || table[i].name == nullptr) return false;
  }
  return true;
}

/// The name of `value` ("unknown" for a value outside the table, e.g. a cast integer).
template <NamedEnum E>
constexpr const char* toString(E value) noexcept {
  const auto i = static_cast<std::size_t>(value);
  return i < kEnumCount<E> ? enumNames(E{})[i].name : "unknown";
}

/// The enumerator named `text` (its name or its alias); nullopt for anything else.
template <NamedEnum E>
constexpr std::optional<E> parseEnum(std::string_view text) noexcept {
  for (const EnumName<E>& entry : enumNames(E{})) {
    if (text == entry.name || (entry.alias != nullptr && text == entry.alias)) return entry.value;
  }
  return std::nullopt;
}

/// The names of E joined by `separator` ("a, b, c"), for help texts and error messages.
template <NamedEnum E>
std::string enumChoices(std::string_view separator = ", ") {
  std::string out;
  for (const EnumName<E>& entry : enumNames(E{})) {
    if (!out.empty()) out += separator;
    out += entry.name;
  }
  return out;
}

/// The names of E with their help texts ("a | b (what b does)"), for a CLI option's help.
template <NamedEnum E>
std::string enumHelp(std::string_view separator = " | ") {
  std::string out;
  for (const EnumName<E>& entry : enumNames(E{})) {
    if (!out.empty()) out += separator;
    out += entry.name;
    if (entry.help != nullptr) out += std::string(" (") + entry.help + ")";
  }
  return out;
}

/// The names of E in order (for bindings that list them).
template <NamedEnum E>
constexpr std::array<const char*, kEnumCount<E>> enumNameList() noexcept {
  std::array<const char*, kEnumCount<E>> names{};
  for (std::size_t i = 0; i < kEnumCount<E>; ++i) names[i] = enumNames(E{})[i].name;
  return names;
}

/// A std::array with one T per enumerator of E, indexed by the enum (`counts[status]++`).
template <NamedEnum E, class T>
struct EnumArray : std::array<T, kEnumCount<E>> {
  using Base = std::array<T, kEnumCount<E>>;
  using Base::operator[];
  constexpr T& operator[](E e) noexcept { return Base::operator[](static_cast<std::size_t>(e)); }
  constexpr const T& operator[](E e) const noexcept { return Base::operator[](static_cast<std::size_t>(e)); }
};

/// Every enumerator of E in order (for loops over the enum).
template <NamedEnum E>
constexpr std::array<E, kEnumCount<E>> enumValues() noexcept {
  std::array<E, kEnumCount<E>> values{};
  for (std::size_t i = 0; i < kEnumCount<E>; ++i) values[i] = enumNames(E{})[i].value;
  return values;
}

}  // namespace hexapose

/// After an enum's table, in the enum's namespace: makes `table` the enum's names (found by
/// argument-dependent lookup) and checks that it lists every enumerator in order from 0 and
/// that the last one is `last` (so an enumerator added without a name does not compile).
#define HEXAPOSE_ENUM_TABLE(E, table, last)                                           \
  constexpr const auto& enumNames(E) noexcept { return table; }                       \
  static_assert(::hexapose::isDenseTable<E>(), #E ": table out of enumerator order"); \
  static_assert(static_cast<std::size_t>(E::last) + 1 == ::hexapose::kEnumCount<E>, #E ": table misses an enumerator")
