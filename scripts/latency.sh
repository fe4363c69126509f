#!/usr/bin/env bash
# scripts/latency.sh [--callgrind CYCLES] [BENCHMARK ARGS...]: the latency tails of the 1 kHz
# path (issues 8 and 14). Builds tests/latency_benchmark into $HEXAPOSE_LATENCY_BUILD
# (default build/release) and runs it with the real-time settings (mlockall, pinned CPU,
# SCHED_FIFO, warm-up; see the header of tests/benchmarks/latency_benchmark.cpp), passing the
# arguments on (e.g. --cycles 200000 --json latency.json --trace trace.csv).
#
# --callgrind CYCLES: instead, runs CYCLES steps (a 1500-cycle record replayed) under
# valgrind's callgrind, collecting only inside PoseCorrector::step, one dump per call, and
# prints the distribution of instructions per step: the code's own work per cycle, which no
# interrupt, preemption or cache of the machine can change. Needs valgrind.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
dir=${HEXAPOSE_LATENCY_BUILD:-$root/build/release}
if [ ! -f "$dir/build.ninja" ]; then
  cmake -S "$root" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$dir" -j 2 --target latency_benchmark >/dev/null
bench="$dir/tests/latency_benchmark"

if [ "${1:-}" = "--callgrind" ]; then
  cycles=${2:?--callgrind needs a cycle count}
  shift 2
  command -v valgrind >/dev/null || { echo "latency.sh: valgrind not found (apt-get install valgrind)" >&2; exit 2; }
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
  valgrind --tool=callgrind --collect-atstart=no --callgrind-out-file="$out/cg.out" \
    "$bench" --callgrind --no-rt --cycles "$cycles" --record 1500 --warmup 100 --jitter-seconds 0 "$@" >/dev/null 2>&1
  # one file per dump, cg.out.1 .. cg.out.N; "summary:" is the dump's instruction count
  for f in "$out"/cg.out.*; do
    sed -n 's/^summary: //p' "$f"
  done | sort -n | awk '{ a[NR] = $1 }
    END {
      if (NR == 0) { print "latency.sh: no callgrind dumps" > "/dev/stderr"; exit 1 }
      med = a[int(NR / 2) + 1]
      printf "instructions per PoseCorrector::step over %d calls (callgrind): min %d, median %d, p99 %d, p99.9 %d, max %d; max / median %.4f\n",
        NR, a[1], med, a[int(NR * 0.99) + 1], a[int(NR * 0.999) + 1], a[NR], a[NR] / med
    }'
  exit 0
fi

exec "$bench" "$@"
