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

# -g1 (line tables: every sanitizer report still names file:line) instead of -g: the full
# debug info of the Eigen-heavy code took 35-45 % of this build's CPU time (three TUs measured,
# GCC 12: 32 -> 20, 33 -> 18, 34 -> 22 s), the largest phase of the run.
echo "== AddressSanitizer + UndefinedBehaviorSanitizer build, tests"
bash scripts/build.sh build/asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" \
  -DHEXAPOSE_SANITIZE=ON -DHEXAPOSE_BUILD_BENCHMARKS=OFF
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build/asan -j 2 --output-on-failure -LE slow

# --- H4 hardening (issue 14): a 10 s smoke run of every libFuzzer target (tests/fuzz, built
# with clang, ASan + UBSan, into build/fuzz); any crash, leak, timeout or UB fails the run.
# The 60 s bounded run of each target is `bash scripts/fuzz.sh`.
echo "== fuzz smoke (10 s per target)"
bash scripts/fuzz.sh 10
