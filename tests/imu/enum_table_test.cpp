// The one outcome vocabulary for the imu and sim enums (tests/common/enum_table_suite.hpp):
// one snake_case spelling each; the scenario files' older `jerk-limited` still parses.
#include <gtest/gtest.h>

#include "enum_table_suite.hpp"
#include "hexapose/imu/allan.hpp"
#include "hexapose/imu/bias_model.hpp"
#include "hexapose/imu/integrate.hpp"
#include "hexapose/imu/reconstruct.hpp"
#include "hexapose/imu/strapdown.hpp"
#include "hexapose/sim/excitation.hpp"
#include "hexapose/sim/profile.hpp"
#include "hexapose/sim/simulation.hpp"

namespace hexapose::test {
namespace {

using ImuEnums = ::testing::Types<imu::SeriesStatus, imu::IntegrationRule, imu::StrapdownStatus, imu::BiasFitStatus,
                                  imu::AllanFitStatus, imu::ReconstructionMethod>;
INSTANTIATE_TYPED_TEST_SUITE_P(Imu, EnumTable, ImuEnums);
using SimEnums = ::testing::Types<sim::SimStatus, sim::ExcitationStatus, sim::IntegratorMethod, sim::ProfileShape>;
INSTANTIATE_TYPED_TEST_SUITE_P(Sim, EnumTable, SimEnums);

TEST(EnumTable, OlderSpellingsStillParse) {
  EXPECT_EQ(parseEnum<sim::ProfileShape>("jerk-limited"), sim::ProfileShape::JerkLimited);
  EXPECT_STREQ(toString(sim::ProfileShape::JerkLimited), "jerk_limited");
  // bias.yaml documents `status: converged` / `degenerate`
  EXPECT_STREQ(toString(imu::BiasFitStatus::Converged), "converged");
  EXPECT_STREQ(toString(imu::BiasFitStatus::Degenerate), "degenerate");
}

TEST(EnumTable, HelpListsTheNamesWithTheirMeaning) {
  EXPECT_EQ(enumHelp<imu::ReconstructionMethod>(),
            "none | linear (eqs. 8-9) | quadratic (eqs. 4-5, end displacement from --encoder) | smoother");
}

}  // namespace
}  // namespace hexapose::test
