#pragma once
/// The one heap-allocation counter of hexapose: of the `hexapose` executable, for `hexapose
/// fk-bench` (allocations per solve are counted, not guessed), and of every test and benchmark
/// program (tests/common/alloc_counter.hpp forwards to it, so each no-allocation test sees what
/// this sees). alloc_count.cpp replaces the global operator new/delete and interposes malloc,
/// calloc, realloc, free, memalign, aligned_alloc and posix_memalign, forwarding to glibc's
/// __libc_* functions, so C libraries (SUNDIALS) and Eigen's std::malloc are counted as well as
/// C++ new. In sanitizer builds the sanitizers own malloc: nothing is interposed there, except
/// that a program compiled with HEXAPOSE_ALLOC_COUNT_NEW_UNDER_SANITIZERS (the tests) still
/// counts operator new.
#include <cstdint>

namespace hexapose::apps {

/// True when malloc and new are both counted; false in sanitizer builds, where
/// allocationCount() is 0 or (HEXAPOSE_ALLOC_COUNT_NEW_UNDER_SANITIZERS) counts new only.
bool allocationCountingEnabled();
/// Allocations (every successful new/malloc/calloc/realloc/aligned request) so far.
std::uint64_t allocationCount();

}  // namespace hexapose::apps
