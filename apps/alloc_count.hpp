#pragma once
/// Heap-allocation counter of the `hexapose` executable, for `hexapose fk-bench` (allocations
/// per solve are counted, not guessed). alloc_count.cpp replaces the global operator new/delete
/// and interposes malloc, calloc, realloc, free, memalign, aligned_alloc and posix_memalign,
/// forwarding to glibc's __libc_* functions, so C libraries (SUNDIALS) are counted as well as
/// C++ ones. Disabled in sanitizer builds (the sanitizers own the allocator there).
#include <cstdint>

namespace hexapose::apps {

/// False when the counter is compiled out (sanitizer builds); allocationCount() is then 0.
bool allocationCountingEnabled();
/// Allocations (every successful new/malloc/calloc/realloc/aligned request) so far.
std::uint64_t allocationCount();

}  // namespace hexapose::apps
