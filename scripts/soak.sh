#!/usr/bin/env bash
# scripts/soak.sh [SECONDS] [SEED]: the full soak of fusion::PoseCorrector (issue 14): one
# hour (3.6 M cycles at 1 kHz, default) of simulated operation with injected faults, the
# same checks as the short form in tests/soak/corrector_soak_test.cpp. Builds the release
# test program into build/release (or $HEXAPOSE_SOAK_BUILD) and prints the fault table.
# HEXAPOSE_SOAK_FAULTS=imu_nan,bad_reset injects only the named kinds.
set -euo pipefail
seconds=${1:-3600}
seed=${2:-14}
root=$(cd "$(dirname "$0")/.." && pwd)
dir=${HEXAPOSE_SOAK_BUILD:-$root/build/release}
if [ ! -f "$dir/build.ninja" ]; then
  cmake -S "$root" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$dir" -j 2 --target hexapose_soak_tests
HEXAPOSE_SOAK_SECONDS=$seconds HEXAPOSE_SOAK_SEED=$seed \
  "$dir/tests/hexapose_soak_tests" --gtest_filter='CorrectorSoak.*'
