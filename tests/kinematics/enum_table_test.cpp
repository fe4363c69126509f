// The one outcome vocabulary for the kinematics enums (tests/common/enum_table_suite.hpp), and
// the spellings docs/formats.md documents for them (the `fk` CSV status column, fk-bench's
// failure statuses): they must not change.
#include <gtest/gtest.h>

#include "enum_table_suite.hpp"
#include "hexapose/fk_peers/fk_bench.hpp"
#include "hexapose/fk_peers/solver.hpp"
#include "hexapose/kinematics/forward.hpp"

namespace hexapose::test {
namespace {

using KinematicsEnums =
    ::testing::Types<FkStatus, fk_peers::SolveStatus, fk_peers::Scenario, fk_peers::CaseKind, fk_peers::Outcome>;
INSTANTIATE_TYPED_TEST_SUITE_P(Kinematics, EnumTable, KinematicsEnums);

TEST(EnumTable, FkStatusKeepsTheDocumentedSpellings) {
  EXPECT_EQ(enumChoices<FkStatus>(), "converged, max_iterations, singular, non_finite");
  EXPECT_EQ(enumChoices<fk_peers::Scenario>(), "tracking, cold, imu, stress");
  EXPECT_STREQ(toString(fk_peers::SolveStatus::MaxIterations), "max_iterations");
}

}  // namespace
}  // namespace hexapose::test
