#!/usr/bin/env bash
# scripts/fuzz.sh [SECONDS] [TARGET...]: builds the libFuzzer targets of tests/fuzz with
# clang (ASan + UBSan, cmake/clang-sanitize.cmake, into build/fuzz or $HEXAPOSE_FUZZ_BUILD: an
# existing tree configured with HEXAPOSE_FUZZ, as run-tests.sh's sanitizer tree, is used as it
# is) and runs each target for
# SECONDS (default 60), two at a time, from its seed corpus tests/fuzz/corpus/<name>
# (fuzz_csv_pose -> csv_pose). New inputs go to build/fuzz/corpus/<name>; a crash, leak,
# timeout (10 s per input) or out-of-memory input goes to build/fuzz/findings/<name>/ and
# makes the exit code 1. Example: bash scripts/fuzz.sh 60; bash scripts/fuzz.sh 300 fuzz_cli
set -euo pipefail
seconds=${1:-60}
shift || true
root=$(cd "$(dirname "$0")/.." && pwd)
dir=${HEXAPOSE_FUZZ_BUILD:-$root/build/fuzz}
if [ ! -f "$dir/CMakeCache.txt" ]; then
  launcher=()
  if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
  cmake -S "$root" -B "$dir" -G Ninja -C "$root/cmake/clang-sanitize.cmake" "${launcher[@]}" \
    -DHEXAPOSE_BUILD_TESTS=OFF >/dev/null
elif ! grep -q '^HEXAPOSE_FUZZ:BOOL=ON' "$dir/CMakeCache.txt"; then
  echo "fuzz.sh: $dir is a build tree without -DHEXAPOSE_FUZZ=ON (remove it or set HEXAPOSE_FUZZ_BUILD)" >&2
  exit 2
fi
cmake --build "$dir" -j 2 --target fuzz_all
if [ $# -gt 0 ]; then targets=("$@"); else mapfile -t targets <"$dir/fuzz-targets.txt"; fi

run_one() {  # run_one TARGET: one bounded libFuzzer run, its log in findings/TARGET/log
  local target=$1 name=${1#fuzz_}
  local work="$dir/corpus/$name" out="$dir/findings/$name"
  mkdir -p "$work" "$out"
  rm -f "$out"/crash-* "$out"/leak-* "$out"/timeout-* "$out"/oom-*
  if (cd "$out" && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
      "$dir/$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
      -print_final_stats=1 "$work" "$root/tests/fuzz/corpus/$name" >"$out/log" 2>&1); then
    echo "$target: ${seconds} s, $(grep -o 'stat::number_of_executed_units: *[0-9]*' "$out/log" | grep -o '[0-9]*$') runs, no finding"
  else
    echo "$target: FINDING (see $out/log):"
    grep -m 3 -E 'ERROR|SUMMARY|runtime error|abort|Test unit written' "$out/log" | sed 's/^/  /'
    return 1
  fi
}
export -f run_one
export dir root seconds
printf '%s\n' "${targets[@]}" | xargs -P 2 -I{} bash -c 'run_one {}'
