// YAML values that name an enumerator are read through the enum's one table
// (hexapose/core/enum_table.hpp): the error names the file, line, key, what it got and the
// names allowed; an older spelling (an alias) still reads.
#include <gtest/gtest.h>

#include <string>

#include "hexapose/io/bias_yaml.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/yaml.hpp"
#include "hexapose/sim/profile.hpp"
#include "hexapose/sim/simulation.hpp"

namespace hexapose {
namespace {

std::string errorOf(const io::YamlView& v) {
  try {
    v.asEnum<sim::ProfileShape>();
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(YamlEnum, NamesAliasesAndErrorsComeFromTheTable) {
  const auto root =
      io::YamlView::loadString("a: quintic\nb: jerk-limited\nc: jerk_limited\nd: s-curve\n", "moves.yaml");
  EXPECT_EQ(root["a"].asEnum<sim::ProfileShape>(), sim::ProfileShape::Quintic);
  EXPECT_EQ(root["b"].asEnum<sim::ProfileShape>(), sim::ProfileShape::JerkLimited);
  EXPECT_EQ(root["c"].asEnum<sim::ProfileShape>(), sim::ProfileShape::JerkLimited);
  const std::string e = errorOf(root["d"]);
  EXPECT_NE(e.find("moves.yaml:4"), std::string::npos) << e;
  EXPECT_NE(e.find("'d'"), std::string::npos) << e;
  EXPECT_NE(e.find("expected one of quintic, jerk_limited, got 's-curve'"), std::string::npos) << e;
  EXPECT_EQ(root.getEnum("missing", sim::IntegratorMethod::Adams), sim::IntegratorMethod::Adams);
}

TEST(YamlEnum, BiasUnitsAreTheirSymbols) {
  EXPECT_STREQ(toString(io::BiasUnit::MetresPerSecond2), "m/s^2");
  EXPECT_EQ(parseEnum<io::BiasUnit>("V"), io::BiasUnit::Volts);
  EXPECT_FALSE(parseEnum<io::BiasUnit>("v").has_value());
}

}  // namespace
}  // namespace hexapose
