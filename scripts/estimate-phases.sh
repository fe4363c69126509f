#!/usr/bin/env bash
# The estimator's 10 % comparison (issue 9) across the encoders' quantisation phase: runs
# `hexapose estimate` with every machine file of commissioning output folders on copies of a
# hexapod scenario whose home pose is moved by a fraction of an encoder count (the same
# machine and motion to the micrometre, another fraction of a count on every strut at the
# start pose), and prints per copy and file name the fused position RMS, how many folders are
# within 10 % of the same folder's truth.yaml, and the two parts of the RMS: the error about
# the record mean and the file's own static TCP error |mean(file) - mean(truth.yaml)|, which
# does not depend on the phase (docs/commissioning.md, "The 10 % comparison across the
# encoders' quantisation phase"). Not a test: 7 copies x files x folders estimate runs.
#   scripts/estimate-phases.sh HEXAPOSE SCENARIO OUTDIR DIR...
# DIR: a `hexapose commission --out DIR` folder (truth.yaml and the machine files to judge:
# every *.yaml but prior.yaml). Needs /usr/bin/python3 with numpy.
set -euo pipefail
if (($# < 4)); then
  echo "usage: $0 HEXAPOSE SCENARIO OUTDIR DIR..." >&2
  exit 2
fi
exe=$1 scenario=$2 out=$3
shift 3
dirs=("$@")
for d in "${dirs[@]}"; do
  [[ -f $d/truth.yaml ]] || { echo "$0: $d/truth.yaml: not found (a simulated commission --out folder)" >&2; exit 2; }
done
mkdir -p "$out"
out=$(cd "$out" && pwd)
# The copies: scenario -> plant -> geometry, each naming the next by an absolute path; prints
# the copies' names, one per line.
mapfile -t variants < <(/usr/bin/python3 - "$scenario" "$out" <<'PY'
import os, re, sys
scenario, out = sys.argv[1:]
def named(path, key):  # the file `path` names under `key`, resolved against its folder
    m = re.search(rf'^{key}:\s*(\S+)', open(path).read(), re.M)
    if not m:
        sys.exit(f"{path}: key '{key}': not found")
    return os.path.abspath(os.path.join(os.path.dirname(path), m.group(1)))
plant = named(scenario, 'plant')
geometry = named(plant, 'geometry')
g = open(geometry).read()
home = re.search(r'^(home_pose:\s*\{position:\s*\[)([^\]]*)(\])', g, re.M)
if not home:
    sys.exit(f"{geometry}: key 'home_pose': expected 'home_pose: {{position: [x, y, z], ...}}'")
p0 = [float(x) for x in home.group(2).split(',')]
s0 = open(scenario).read()
# the scenario's other relative paths (the sensor file) stay the original folder's
s0 = re.sub(r'^(sensor:\s*)(\S+)', lambda m: m.group(1) + os.path.abspath(os.path.join(os.path.dirname(scenario), m.group(2))),
            s0, flags=re.M)
# name: home position shift [m] (x, y, z), a fraction of the 1 um count on every strut
variants = {'0': (0, 0, 0), 'z25': (0, 0, 2.5e-7), 'z50': (0, 0, 5e-7), 'z75': (0, 0, 7.5e-7),
            'x50': (5e-7, 0, 0), 'y50': (0, 5e-7, 0), 'xy': (3e-7, -4e-7, 0)}
for name, d in variants.items():
    p = [a + b for a, b in zip(p0, d)]
    gv = g[:home.start()] + home.group(1) + ', '.join(repr(x) for x in p) + home.group(3) + g[home.end():]
    open(f'{out}/geometry-{name}.yaml', 'w').write(gv)
    pl = re.sub(r'^geometry:\s*\S+', f'geometry: {out}/geometry-{name}.yaml', open(plant).read(), flags=re.M)
    open(f'{out}/plant-{name}.yaml', 'w').write(pl)
    open(f'{out}/scenario-{name}.yaml', 'w').write(re.sub(r'^plant:\s*\S+', f'plant: {out}/plant-{name}.yaml', s0, flags=re.M))
    print(name)
PY
)
((${#variants[@]} == 7)) || exit 2
# one estimate: copy name, folder tag, file base name, machine file
run_one() {
  "$exe" estimate --scenario "$out/scenario-$1.yaml" --machine "$4" --out "$out/$1/$2/$3" > /dev/null 2>&1 ||
    echo "estimate failed: $exe estimate --scenario $out/scenario-$1.yaml --machine $4" >&2
}
export -f run_one
export exe out
for v in "${variants[@]}"; do
  for d in "${dirs[@]}"; do
    for f in "$d"/*.yaml; do
      [[ $(basename "$f") == prior.yaml ]] && continue
      echo "$v $(basename "$d") $(basename "$f" .yaml) $f"
    done
  done
done | xargs -P "${JOBS:-2}" -L 1 bash -c 'run_one "$@"' _
/usr/bin/python3 - "$out" "${variants[@]}" <<'PY'
import os, sys
import numpy as np
out, variants = sys.argv[1], sys.argv[2:]
def err(path):
    rows = [l.split(',') for l in open(f'{path}/estimate.csv') if l[:1].isdigit()]
    header = [l for l in open(f'{path}/estimate.csv') if l.startswith('t,')][0].strip().split(',')
    c = [header.index(k) for k in ('tcp_err_x', 'tcp_err_y', 'tcp_err_z')]
    return np.array([[float(r[i]) for i in c] for r in rows]) * 1e6
print('| copy | file | folders | position RMS mean [um] | within 10 % of truth.yaml | about the mean [um] | static |mean - truth mean| [um] |')
print('|---|---|---|---|---|---|---|')
for v in variants:
    folders = sorted(os.listdir(f'{out}/{v}'))
    names = sorted({f for d in folders for f in os.listdir(f'{out}/{v}/{d}')}, key=lambda n: (n != 'truth', n))
    truth = {d: err(f'{out}/{v}/{d}/truth') for d in folders if os.path.exists(f'{out}/{v}/{d}/truth/estimate.csv')}
    for n in names:
        rms, about, static, within = [], [], [], 0
        for d in folders:
            p = f'{out}/{v}/{d}/{n}'
            if not os.path.exists(f'{p}/estimate.csv') or d not in truth:
                continue
            e, t = err(p), truth[d]
            r = np.sqrt((e ** 2).sum(1).mean())
            rms.append(r)
            within += r <= 1.1 * np.sqrt((t ** 2).sum(1).mean())
            about.append(np.sqrt(((e - e.mean(0)) ** 2).sum(1).mean()))
            static.append(np.linalg.norm(e.mean(0) - t.mean(0)))
        if rms:
            print(f'| {v} | {n} | {len(rms)} | {np.mean(rms):.3f} | {within} | {np.mean(about):.3f} | {np.mean(static):.3f} |')
PY
