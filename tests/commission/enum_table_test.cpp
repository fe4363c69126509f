// The one outcome vocabulary for the commissioning status (tests/common/enum_table_suite.hpp).
#include <gtest/gtest.h>

#include "enum_table_suite.hpp"
#include "hexapose/commission/identify.hpp"

namespace hexapose::test {
namespace {

using CommissionEnums = ::testing::Types<commission::IdentifyStatus>;
INSTANTIATE_TYPED_TEST_SUITE_P(Commission, EnumTable, CommissionEnums);

// machine.yaml's header comment said `status no-convergence` before issue 13: that spelling
// still parses, snake_case is what is written now.
TEST(IdentifyStatusNames, OldSpellingStillParses) {
  using commission::IdentifyStatus;
  EXPECT_EQ(parseEnum<IdentifyStatus>("no-convergence"), IdentifyStatus::NoConvergence);
  EXPECT_EQ(parseEnum<IdentifyStatus>("covariance-failed"), IdentifyStatus::CovarianceFailed);
  EXPECT_EQ(parseEnum<IdentifyStatus>("solver-failed"), IdentifyStatus::SolverFailed);
  EXPECT_STREQ(toString(IdentifyStatus::NoConvergence), "no_convergence");
}

}  // namespace
}  // namespace hexapose::test
