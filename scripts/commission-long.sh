#!/usr/bin/env bash
# A long commissioning record (issue 15) and `hexapose commission --chunk-seconds` on it: one
# simulated run of config/scenarios/commissioning.yaml's excitation repeated to MINUTES minutes
# (each block starts and ends at rest at home; one continuous run of the shared plant, its
# own noise throughout), written by `simulate`, then identified chunk by chunk from the files
# (read a chunk at a time, never whole). Prints samples, wall time, CPU time and peak RSS of
# the identification, and its summary lines.
#   HEXAPOSE=build/release/apps/hexapose DIR=/tmp/hexapose-commission-long scripts/commission-long.sh [MINUTES] [CHUNK_S]
# Defaults: 30 minutes, 15 s chunks. The record (~0.5 GB of CSV per 30 min) is deleted unless
# KEEP=1. Needs python3 and /usr/bin/time.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
hexapose=${HEXAPOSE:-$root/build/release/apps/hexapose}
dir=${DIR:-/tmp/hexapose-commission-long}
minutes=${1:-30}
chunk=${2:-15}
mkdir -p "$dir"
python3 - "$root/config/scenarios/commissioning.yaml" "$dir/long.yaml" "$minutes" <<'PY'
import os, sys
src, out, minutes = sys.argv[1], sys.argv[2], float(sys.argv[3])
lines = open(src).read().split("\n")
at = lines.index("moves:")
head, moves = lines[:at + 1], [l for l in lines[at + 1:] if l.strip()]
here = os.path.dirname(os.path.abspath(src))
for i, l in enumerate(head):
    for key in ("plant: ", "sensor: "):
        if l.startswith(key):
            head[i] = key + os.path.normpath(os.path.join(here, l[len(key):].strip()))
    if l.startswith("name: "):
        head[i] = "name: commissioning-long"
repeats = max(1, -(-round(minutes * 60 - 1) // 59))  # 1 s of rest, then 59 s per block
open(out, "w").write("\n".join(head + moves * repeats) + "\n")
PY
"$hexapose" simulate --scenario "$dir/long.yaml" --out "$dir/sim" > /dev/null
# The prior a user starts from (the plant file's nominal section and the sensor file), as
# `commission` writes it, from the short test record of the same machine.
"$hexapose" commission --scenario "$root/tests/commission/data/commission-short.yaml" --out "$dir/prior" > /dev/null
rec="$dir/sim/run-01"
samples=$(($(grep -vc '^#' "$rec/imu.csv") - 1))
/usr/bin/time -v -o "$dir/time.txt" "$hexapose" commission --imu "$rec/imu.csv" --encoders "$rec/encoders.csv" \
  --commanded "$rec/commanded.csv" --geometry "$dir/sim/geometry.yaml" --sensor "$dir/sim/sensor.yaml" \
  --prior "$dir/prior/prior.yaml" --chunk-seconds "$chunk" --out "$dir/out" --json "$dir/out.json" > "$dir/stdout.txt" \
  2> "$dir/stderr.txt" || echo "commission: exit $? (see $dir/stderr.txt)" >&2
wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, p, ":"); s = 0; for (i = 1; i <= n; i++) s = s * 60 + p[i]; print s}' "$dir/time.txt")
cpu=$(awk -F': ' '/User time|System time/ {s += $2} END {printf "%.1f", s}' "$dir/time.txt")
rss=$(awk -F': ' '/Maximum resident set size/ {printf "%.1f", $2 / 1024}' "$dir/time.txt")
printf '| record | samples | chunk [s] | wall [s] | CPU user+sys [s] | peak RSS [MB] |\n|---|---|---|---|---|---|\n'
length=$(awk -v n="$samples" 'BEGIN {printf "%.1f", n / 60000}')  # minutes at 1 kHz (whole excitation blocks)
printf '| %s min | %d | %s | %.1f | %s | %s |\n' "$length" "$samples" "$chunk" "$wall" "$cpu" "$rss"
head -3 "$dir/stdout.txt"
[ "${KEEP:-0}" = 1 ] || rm -rf "$dir/sim"
