#pragma once
/// Typed property tests of an enum's one table (hexapose/core/enum_table.hpp), instantiated by
/// each module's tests for its enums:
///   using MyEnums = ::testing::Types<FkStatus, SolveStatus>;
///   INSTANTIATE_TYPED_TEST_SUITE_P(Kinematics, EnumTable, MyEnums);
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "hexapose/core/enum_table.hpp"

namespace hexapose::test {

template <class E>
class EnumTable : public ::testing::Test {};
TYPED_TEST_SUITE_P(EnumTable);

// Every enumerator has one snake_case name, no two share one, and the name parses back.
TYPED_TEST_P(EnumTable, NamesAreSnakeCaseUniqueAndParseBack) {
  using E = TypeParam;
  std::set<std::string> seen;
  for (const E e : enumValues<E>()) {
    const std::string name = toString(e);
    EXPECT_FALSE(name.empty());
    EXPECT_EQ(name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_"), std::string::npos) << name;
    EXPECT_NE(name.front(), '_') << name;
    EXPECT_TRUE(seen.insert(name).second) << "name used twice: " << name;
    EXPECT_EQ(parseEnum<E>(name), e) << name;
  }
  EXPECT_EQ(seen.size(), kEnumCount<E>);
  EXPECT_EQ(enumChoices<E>().size(), [&] {
    std::size_t n = 0;
    for (const auto& s : seen) n += s.size();
    return n + 2 * (seen.size() - 1);  // ", " between names
  }());
}

// An alias (an older spelling) parses to its enumerator and is nobody's name; anything else
// and a value outside the table are rejected and named "unknown".
TYPED_TEST_P(EnumTable, AliasesParseAndUnknownsAreRejected) {
  using E = TypeParam;
  for (const EnumName<E>& entry : enumNames(E{})) {
    if (entry.alias == nullptr) continue;
    EXPECT_EQ(parseEnum<E>(entry.alias), entry.value) << entry.alias;
    for (const E other : enumValues<E>()) EXPECT_NE(std::string(toString(other)), entry.alias);
  }
  EXPECT_FALSE(parseEnum<E>("").has_value());
  EXPECT_FALSE(parseEnum<E>("no_such_name").has_value());
  EXPECT_FALSE(parseEnum<E>(std::string(toString(enumValues<E>()[0])) + " ").has_value());
  EXPECT_STREQ(toString(static_cast<E>(kEnumCount<E>)), "unknown");
}

// An EnumArray holds one slot per enumerator, indexed by the enum.
TYPED_TEST_P(EnumTable, EnumArrayIsIndexedByTheEnum) {
  using E = TypeParam;
  EnumArray<E, int> counts{};
  EXPECT_EQ(counts.size(), kEnumCount<E>);
  for (const E e : enumValues<E>()) counts[e] += static_cast<int>(e) + 1;
  for (std::size_t i = 0; i < counts.size(); ++i) EXPECT_EQ(counts[i], static_cast<int>(i) + 1);
}

REGISTER_TYPED_TEST_SUITE_P(EnumTable, NamesAreSnakeCaseUniqueAndParseBack, AliasesParseAndUnknownsAreRejected,
                            EnumArrayIsIndexedByTheEnum);

}  // namespace hexapose::test
