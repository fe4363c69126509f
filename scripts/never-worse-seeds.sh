#!/usr/bin/env bash
# Issue 8's "never worse than the encoders" target over many seeds: runs `hexapose estimate`
# on each scenario x sensor for seeds FIRST..FIRST+N-1 (two at a time, niced), prints per run
# fused against encoder_fk (position RMS / max [um], rotation RMS / max [urad]) with a `*`
# on every fused figure above the encoders', then a summary per scenario x sensor.
# Not a test: 160 runs (the four hexapod scenarios, both IMUs) take a few minutes on this machine.
#   scripts/never-worse-seeds.sh [HEXAPOSE] [N] [FIRST] [OUTDIR]
# SCENARIOS and SENSORS (space-separated paths) override the defaults; JOBS the parallelism;
# EXTRA more estimate flags for every run, e.g. EXTRA="--machine comm/machine.yaml" (with one
# sensor in SENSORS: a machine file belongs to the IMU it was commissioned with).
set -euo pipefail
exe=${1:-build/release/apps/hexapose}
n=${2:-20}
first=${3:-1}
out=${4:-$(mktemp -d)}
scenarios=${SCENARIOS:-"config/scenarios/hexapod-100mm.yaml config/scenarios/hexapod-contour.yaml config/scenarios/commissioning.yaml config/scenarios/hexapod-dwell.yaml"}
sensors=${SENSORS:-"config/sensors/mems-industrial.yaml config/sensors/navigation-grade.yaml"}
jobs=${JOBS:-2}
EXTRA=${EXTRA:-}
mkdir -p "$out"
runs=()
for sc in $scenarios; do
  for se in $sensors; do
    for ((s = first; s < first + n; ++s)); do
      runs+=("$sc|$se|$s")
    done
  done
done
run_one() {
  IFS='|' read -r sc se s <<<"$1"
  tag="$(basename "$sc" .yaml)_$(basename "$se" .yaml)_$s"
  # shellcheck disable=SC2086  # EXTRA is a list of flags
  nice -n 10 "$exe" estimate --scenario "$sc" --sensor "$se" --seed "$s" $EXTRA --json "$out/$tag.json" \
    >"$out/$tag.log" 2>&1 || echo "$tag: exit $? (see $out/$tag.log)" >&2
}
export -f run_one
export exe out EXTRA
printf '%s\n' "${runs[@]}" | xargs -P "$jobs" -I{} bash -c 'run_one "$@"' _ {}
python3 - "$out" "$first" "$n" "$scenarios" "$sensors" <<'PY'
import json, sys, os
out, first, n = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
scenarios, sensors = sys.argv[4].split(), sys.argv[5].split()
keys = [("pos_rms_m", 1e6), ("pos_max_m", 1e6), ("rot_rms_rad", 1e6), ("rot_max_rad", 1e6)]
base = lambda p: os.path.splitext(os.path.basename(p))[0]
summary = []
print("| scenario | sensor | seed | fused pos RMS / max [um] | encoder | fused rot RMS / max [urad] | encoder |")
print("|---|---|---|---|---|---|---|")
for sc in scenarios:
    for se in sensors:
        worse_runs, fused_rows, missing = [], [], 0
        for s in range(first, first + n):
            path = f"{out}/{base(sc)}_{base(se)}_{s}.json"
            if not os.path.exists(path):
                missing += 1
                continue
            rows = {r["row"]: r for r in json.load(open(path))}
            f, e = rows["fused"], rows["encoder_fk"]
            fv = [f[k] * u for k, u in keys]
            ev = [e[k] * u for k, u in keys]
            # 1e-9 relative: a fused pose that is the encoder FK itself prints equal.
            flag = [a > b * (1 + 1e-9) for a, b in zip(fv, ev)]
            cell = lambda i: f"{fv[i]:.2f}{'*' if flag[i] else ''}"
            print(f"| {base(sc)} | {base(se)} | {s} | {cell(0)} / {cell(1)} | {ev[0]:.2f} / {ev[1]:.2f} "
                  f"| {cell(2)} / {cell(3)} | {ev[2]:.2f} / {ev[3]:.2f} |")
            fused_rows.append((fv, ev))
            if any(flag):
                worse_runs.append(s)
        summary.append((base(sc), base(se), fused_rows, worse_runs, missing))
print()
print("| scenario | sensor | runs | fused pos RMS mean / worst [um] | pos max worst | rot RMS mean / worst [urad] | rot max worst | seeds worse than encoder_fk |")
print("|---|---|---|---|---|---|---|---|")
for sc, se, rows, worse, missing in summary:
    if not rows:
        print(f"| {sc} | {se} | 0 | - | - | - | - | - |")
        continue
    col = lambda i: [r[0][i] for r in rows]
    mean = lambda v: sum(v) / len(v)
    print(f"| {sc} | {se} | {len(rows)}{f' ({missing} missing)' if missing else ''} "
          f"| {mean(col(0)):.2f} / {max(col(0)):.2f} | {max(col(1)):.2f} "
          f"| {mean(col(2)):.2f} / {max(col(2)):.2f} | {max(col(3)):.2f} "
          f"| {' '.join(map(str, worse)) if worse else 'none'} |")
PY
