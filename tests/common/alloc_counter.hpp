#pragma once
/// Counts every global operator new in the test process (tests/common/alloc_counter.cpp
/// replaces them), so a test can prove a code path allocates nothing:
///   const auto before = hexapose::test::allocationCount();
///   ... code under test ...
///   EXPECT_EQ(hexapose::test::allocationCount() - before, 0u);
#include <cstddef>

namespace hexapose::test {
std::size_t allocationCount();
}
