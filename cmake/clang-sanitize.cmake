# Initial cache (cmake -C) of the one sanitizer tree: the test suites and the libFuzzer
# targets, built with clang under AddressSanitizer + UndefinedBehaviorSanitizer
# (-DHEXAPOSE_FUZZ=ON implies HEXAPOSE_SANITIZE). scripts/run-tests.sh configures build/asan
# with it and scripts/fuzz.sh build/fuzz, so the two trees cannot drift apart. Line tables
# only: every report still names file:line, and full debug info was 35-45 % of the build.
# Entries already in an existing tree's cache are kept (cmake -C never overrides them).
set(CMAKE_C_COMPILER clang CACHE FILEPATH "C compiler of the sanitizer tree")
set(CMAKE_CXX_COMPILER clang++ CACHE FILEPATH "C++ compiler of the sanitizer tree")
set(CMAKE_BUILD_TYPE Debug CACHE STRING "Build type")
set(CMAKE_CXX_FLAGS_DEBUG "-O1 -gline-tables-only" CACHE STRING "Flags of the sanitizer tree")
set(HEXAPOSE_FUZZ ON CACHE BOOL "libFuzzer targets (implies HEXAPOSE_SANITIZE)")
set(HEXAPOSE_BUILD_BENCHMARKS OFF CACHE BOOL "No benchmarks under the sanitizers")
