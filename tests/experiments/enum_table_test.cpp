// The one outcome vocabulary for the experiments' statuses (tests/common/enum_table_suite.hpp).
#include <gtest/gtest.h>

#include "enum_table_suite.hpp"
#include "hexapose/experiments/paper.hpp"

namespace hexapose::test {
namespace {

using ExperimentEnums = ::testing::Types<experiments::PaperStatus>;
INSTANTIATE_TYPED_TEST_SUITE_P(Experiments, EnumTable, ExperimentEnums);

}  // namespace
}  // namespace hexapose::test
