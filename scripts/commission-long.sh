#!/usr/bin/env bash
# A long commissioning record (issue 15) and `hexapose commission --chunk-seconds` on it: one
# simulated run of config/scenarios/commissioning.yaml's excitation repeated to MINUTES minutes
# (each block starts and ends at rest at home; one continuous run of the shared plant, its
# own noise throughout), written by `simulate`, then identified chunk by chunk from the files
# (read a chunk at a time, never whole). Prints samples, wall time, CPU time and peak RSS of
# the identification, its summary lines, and the identified parameters against the truth.
#   HEXAPOSE=build/release/apps/hexapose DIR=/tmp/hexapose-commission-long scripts/commission-long.sh [MINUTES] [CHUNK_S] [EVERY]
# Defaults: 30 minutes, 15 s chunks, every chunk solved. EVERY = k > 1 is the documented
# decimation `commission --chunk-every k`: only every k-th chunk is solved (the rest read and
# checked), e.g. `scripts/commission-long.sh 30 10 30` solves 6 chunks of about 10 s spread
# over the 30 minutes (about the solve of one 60-s record; 30 chunks of ~10.2 s are ~5 excitation
# blocks and 8 s, so successive solved chunks fall about 8 s further into the 59-s block).
# The truth (the plant file's as-built values, the sensor's calibration at the run's time since
# power-on) and the prior come from a 5.5-s slice of the same scenario run by `commission
# --scenario` (its JSON has the truth column); the long record itself is read as recorded files,
# without the truth. The record (~0.5 GB of CSV per 30 min) is deleted unless KEEP=1. Needs
# python3 and /usr/bin/time.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
hexapose=${HEXAPOSE:-$root/build/release/apps/hexapose}
dir=${DIR:-/tmp/hexapose-commission-long}
minutes=${1:-30}
chunk=${2:-15}
every=${3:-1}
mkdir -p "$dir"
python3 - "$root/config/scenarios/commissioning.yaml" "$dir/long.yaml" "$minutes" "$dir/slice.yaml" <<'PY'
import os, sys
src, out, minutes, slice_out = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4]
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
# the first eight doublet moves (four lines each: position, rpy, profile, dwell): same plant,
# sensor and power-on time, so the same truth and prior
open(slice_out, "w").write("\n".join(head + moves[:8 * 4]).replace("name: commissioning-long", "name: commissioning-slice") + "\n")
PY
"$hexapose" simulate --scenario "$dir/long.yaml" --out "$dir/sim" > /dev/null
# The prior a user starts from (the plant file's nominal section and the sensor file), as
# `commission` writes it, and the truth, from the slice of the same scenario.
"$hexapose" commission --scenario "$dir/slice.yaml" --out "$dir/prior" --json "$dir/truth.json" > "$dir/slice.txt"
rec="$dir/sim/run-01"
samples=$(($(grep -vc '^#' "$rec/imu.csv") - 1))
/usr/bin/time -v -o "$dir/time.txt" "$hexapose" commission --imu "$rec/imu.csv" --encoders "$rec/encoders.csv" \
  --commanded "$rec/commanded.csv" --geometry "$dir/sim/geometry.yaml" --sensor "$dir/sim/sensor.yaml" \
  --prior "$dir/prior/prior.yaml" --chunk-seconds "$chunk" --chunk-every "$every" --out "$dir/out" --json "$dir/out.json" > "$dir/stdout.txt" \
  2> "$dir/stderr.txt" || echo "commission: exit $? (see $dir/stderr.txt)" >&2
wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, p, ":"); s = 0; for (i = 1; i <= n; i++) s = s * 60 + p[i]; print s}' "$dir/time.txt")
cpu=$(awk -F': ' '/User time|System time/ {s += $2} END {printf "%.1f", s}' "$dir/time.txt")
rss=$(awk -F': ' '/Maximum resident set size/ {printf "%.1f", $2 / 1024}' "$dir/time.txt")
printf '| record | samples | chunk [s] | every | wall [s] | CPU user+sys [s] | peak RSS [MB] |\n|---|---|---|---|---|---|---|\n'
length=$(awk -v n="$samples" 'BEGIN {printf "%.1f", n / 60000}')  # minutes at 1 kHz (whole excitation blocks)
printf '| %s min | %d | %s | %s | %.1f | %s | %s |\n' "$length" "$samples" "$chunk" "$every" "$wall" "$cpu" "$rss"
head -4 "$dir/stdout.txt"
# identified against the truth: every observable parameter's error in its own sigma
[ -s "$dir/out.json" ] && python3 - "$dir/out.json" "$dir/truth.json" <<'PY'
import json, sys
fit, truth = json.load(open(sys.argv[1])), {p["name"]: p["truth"] for p in json.load(open(sys.argv[2]))}
rows = [(p["name"], p["unit"], p["estimate"], p["sigma"], truth[p["name"]]) for p in fit if p["observable"]]
print("\n| parameter | unit | identified | 1-sigma | truth | err/sigma |\n|---|---|---|---|---|---|")
for name, unit, e, s, t in rows:
    print("| %s | %s | %.6g | %.3g | %.6g | %+.2f |" % (name, unit, e, s, t, (e - t) / s))
z = [abs(e - t) / s for _, _, e, s, t in rows]
print("\n%d observable of %d parameters; |err| <= 1 sigma: %d, <= 3 sigma: %d, worst %.1f sigma (%s)" % (
    len(rows), len(fit), sum(v <= 1 for v in z), sum(v <= 3 for v in z), max(z), rows[z.index(max(z))][0]))
PY
[ "${KEEP:-0}" = 1 ] || rm -rf "$dir/sim"
