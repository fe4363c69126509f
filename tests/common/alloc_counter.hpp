#pragma once
/// Counts every heap allocation of the test process, so a test can prove a code path
/// allocates nothing:
///   const auto before = hexapose::test::allocationCount();
///   ... code under test ...
///   EXPECT_EQ(hexapose::test::allocationCount() - before, 0u);
/// It is the counter of the hexapose executable (apps/alloc_count.cpp, linked into every test
/// and benchmark program through hexapose_test_common): operator new and malloc, calloc,
/// realloc and the aligned allocators, so Eigen's std::malloc is caught in a Release build.
/// Under the sanitizers, which own malloc, only operator new is counted.
#include <cstddef>

#include "../../apps/alloc_count.hpp"

namespace hexapose::test {
/// Allocations so far (malloc family and new; new only in sanitizer builds).
inline std::size_t allocationCount() { return static_cast<std::size_t>(apps::allocationCount()); }
/// True when malloc is counted as well as new (false in sanitizer builds).
inline bool mallocIsCounted() { return apps::allocationCountingEnabled(); }
}  // namespace hexapose::test
