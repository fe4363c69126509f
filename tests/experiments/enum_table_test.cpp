// The one outcome vocabulary for the experiments' statuses (tests/common/enum_table_suite.hpp).
#include <gtest/gtest.h>

#include "enum_table_suite.hpp"
#include "hexapose/experiments/closed_loop.hpp"
#include "hexapose/experiments/paper.hpp"

namespace hexapose::test {
namespace {

using ExperimentEnums = ::testing::Types<experiments::PaperStatus, experiments::ClosedLoopStatus>;
INSTANTIATE_TYPED_TEST_SUITE_P(Experiments, EnumTable, ExperimentEnums);

// The kebab-case names written before issue 13 still parse; only snake_case is written.
TEST(ClosedLoopStatusNames, OldSpellingStillParses) {
  using experiments::ClosedLoopStatus;
  EXPECT_EQ(parseEnum<ClosedLoopStatus>("margins-refused"), ClosedLoopStatus::MarginsRefused);
  EXPECT_EQ(parseEnum<ClosedLoopStatus>("margins_refused"), ClosedLoopStatus::MarginsRefused);
  EXPECT_STREQ(toString(ClosedLoopStatus::NoPlatformModel), "no_platform_model");
}

}  // namespace
}  // namespace hexapose::test
