#!/usr/bin/env bash
# The test command (README, .ci/run): installs what is missing, checks formatting, builds
# the release and the sanitizer builds and runs every test, benchmarks briefly.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/install-deps.sh

echo "== format check (.clang-format)"
git ls-files '*.cpp' '*.hpp' | xargs clang-format --dry-run --Werror

# The release pass includes the installed-package tests (ctest label `package`: cmake --install
# into build/release/tests/package/prefix, consumers, the README's C++ example, the installed
# binary); the sanitizer build does not define them.
echo "== release build (-O2 -DNDEBUG), tests and brief benchmarks"
bash scripts/build.sh build/release -DCMAKE_BUILD_TYPE=Release
ctest --test-dir build/release -j 2 --output-on-failure

# One sanitizer tree for the test suites and the fuzz targets (cmake/clang-sanitize.cmake:
# clang, AddressSanitizer + UndefinedBehaviorSanitizer, -DHEXAPOSE_FUZZ=ON, line tables only,
# so every report still names file:line). Measured: clang compiles these Eigen-heavy sources
# in about 0.65 x GCC 12's CPU time at the same flags (three TUs: 19.3 -> 12.3, 18.8 -> 12.4,
# 18.8 -> 13.8 s), and the fuzz targets no longer need a second build of every library.
echo "== AddressSanitizer + UndefinedBehaviorSanitizer build (clang, with the fuzz targets), tests"
if [ -f build/asan/CMakeCache.txt ] && ! grep -q '^HEXAPOSE_FUZZ:BOOL=ON' build/asan/CMakeCache.txt; then
  rm -rf build/asan  # a sanitizer tree of an older checkout (GCC, no fuzz targets)
fi
bash scripts/build.sh build/asan -C "$root/cmake/clang-sanitize.cmake"
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build/asan -j 2 --output-on-failure -LE slow

# --- H4 hardening (issue 14): a 10 s smoke run of every libFuzzer target (tests/fuzz, built
# above); any crash, leak, timeout or UB fails the run. The 60 s bounded run of each target is
# `bash scripts/fuzz.sh`.
echo "== fuzz smoke (10 s per target)"
HEXAPOSE_FUZZ_BUILD="$root/build/asan" bash scripts/fuzz.sh 10
