#!/usr/bin/env bash
# Long records for `hexapose estimate` (issue 15): simulates hexapod-100mm once, makes records
# of the given lengths at 1 kHz by repeating that run forward and backward (the backward half
# is the run time-reversed: same poses, lengths and specific force, angular rate negated; it
# starts and ends at rest, so the halves join), runs `hexapose estimate` on each with the
# truth, and prints the curve: length, samples, wall time, samples/s, peak RSS.
#   HEXAPOSE=build/release/apps/hexapose DIR=/tmp/hexapose-long scripts/long-records.sh 10 60 480
# SMOOTH=1 runs `estimate --smooth` instead (the windowed RTS smoother over the filter, its
# forward records beyond 4096 per window spilled to a std::tmpfile; OUT/smoothed.csv beside
# estimate.csv):
#   SMOOTH=1 HEXAPOSE=build/release/apps/hexapose scripts/long-records.sh 60
# Arguments: record lengths in minutes (default 10 60). The records are deleted after each run
# unless KEEP=1 (an 8-h set is ~29 M rows, about 9 GB of CSV). Needs python3 and /usr/bin/time.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
hexapose=${HEXAPOSE:-$root/build/release/apps/hexapose}
dir=${DIR:-/tmp/hexapose-long}
minutes=("$@")
[ ${#minutes[@]} -gt 0 ] || minutes=(10 60)
# The flex-aware filter from the drawing (config/machines/machine-tool.yaml: 60 kg moving mass,
# one strut stiffness from its 40 Hz mode, mass / stiffness 4.08e-6 s^2 as `estimate
# --scenario` prints); FLEX="" runs without the compliance model.
flex=${FLEX---platform-mass 60 --strut-stiffness 1.47e7}
smooth=()
[ "${SMOOTH:-0}" = 1 ] && smooth=(--smooth)
mkdir -p "$dir"
"$hexapose" simulate --scenario "$root/config/scenarios/hexapod-100mm.yaml" --out "$dir/base" > /dev/null

make_record() {  # minutes -> $dir/rec-<minutes>/{imu,encoders,commanded,truth}.csv
  python3 - "$dir/base/run-01" "$dir/rec-$1" "$1" <<'PY'
import os, sys
src, out, minutes = sys.argv[1], sys.argv[2], float(sys.argv[3])
os.makedirs(out, exist_ok=True)
def load(name):
    lines = [l.rstrip("\n") for l in open(os.path.join(src, name)) if l.strip() and not l.startswith("#")]
    return lines[0], [l.split(",", 1) for l in lines[1:]]
files = {n: load(n + ".csv") for n in ("imu", "encoders", "commanded", "truth")}
t = [float(r[0]) for r in files["imu"][1]]
n, T = len(t), t[-1] - t[0]
def negate_gyro(rest):  # ax,ay,az,wx,wy,wz -> the time-reversed run's sample
    c = rest.split(",")
    return ",".join(c[:3] + [repr(-float(v)) for v in c[3:6]] + c[6:])
# one period: the run forward (rows 0..n-1), then backward (rows n-2..1), 2 (n - 1) rows
offsets = [t[i] - t[0] for i in range(n)] + [2 * T - (t[i] - t[0]) for i in range(n - 2, 0, -1)]
period, rows = 2 * T, int(round(minutes * 60 * 1000)) + 1
for name, (header, body) in files.items():
    fwd = [r[1] for r in body]
    back = [negate_gyro(fwd[i]) if name == "imu" else fwd[i] for i in range(n - 2, 0, -1)]
    block = fwd + back
    with open(os.path.join(out, name + ".csv"), "w", buffering=1 << 22) as f:
        f.write(header + "\n")
        k = 0
        while k < rows:
            rep, i = divmod(k, len(block))
            m = min(len(block) - i, rows - k)
            base = t[0] + rep * period
            f.write("".join("%.9f,%s\n" % (base + offsets[j], block[j]) for j in range(i, i + m)))
            k += m
PY
}

printf '| record | command | samples | wall [s] | CPU user+sys [s] | samples/s (wall) | peak RSS [MB] | estimate.csv [MB] |\n|---|---|---|---|---|---|---|---|\n'
for m in "${minutes[@]}"; do
  make_record "$m"
  rec="$dir/rec-$m"
  /usr/bin/time -v -o "$rec/time.txt" "$hexapose" estimate --imu "$rec/imu.csv" --encoders "$rec/encoders.csv" \
    --commanded "$rec/commanded.csv" --truth "$rec/truth.csv" --sensor "$dir/base/sensor.yaml" \
    --geometry "$dir/base/geometry.yaml" $flex ${smooth[@]+"${smooth[@]}"} --out "$rec/out" --json "$rec/out.json" \
    2> "$rec/stderr.txt" > "$rec/stdout.txt"
  samples=$(($(grep -vc '^#' "$rec/imu.csv") - 1))
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, p, ":"); s = 0; for (i = 1; i <= n; i++) s = s * 60 + p[i]; print s}' "$rec/time.txt")
  cpu=$(awk -F': ' '/User time|System time/ {s += $2} END {printf "%.1f", s}' "$rec/time.txt")
  rss=$(awk -F': ' '/Maximum resident set size/ {printf "%.1f", $2 / 1024}' "$rec/time.txt")
  size=$(du -m "$rec/out/estimate.csv" | cut -f1)
  label=""
  [ ${#smooth[@]} -eq 0 ] || label=" --smooth"  # (an empty array's ${a[@]+...} expands to no word at all)
  printf '| %s min | estimate%s | %d | %.1f | %s | %.0f | %s | %s |\n' "$m" "$label" "$samples" "$wall" "$cpu" \
    "$(echo "$samples / $wall" | bc -l)" "$rss" "$size"
  [ ${#smooth[@]} -eq 0 ] || grep -E '^\| hexapose fused' "$rec/stdout.txt" || true
  [ "${KEEP:-0}" = 1 ] || rm -rf "$rec"
done
