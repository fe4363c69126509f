#!/usr/bin/env bash
# Commissioning over many seeds (issue 9's table): runs `hexapose commission` on one
# scenario for seeds FIRST..FIRST+N-1 and prints per parameter the mean |error|, the max
# |error| (identified - truth, SI units) and the 3-sigma coverage (fraction of runs with
# |error| <= 3 sigma). Not a test: it takes minutes per seed on the 60 s scenario. Arguments
# after OUTDIR go to every `hexapose commission` (e.g. --quantisation-correlation white);
# the table shows the JSON's sigma and, where it differs, its white_sigma's mean and coverage.
#   scripts/commission-seeds.sh [HEXAPOSE] [SCENARIO] [N] [FIRST] [OUTDIR] [FLAGS...]
set -euo pipefail
exe=${1:-build/release/apps/hexapose}
scenario=${2:-config/scenarios/commissioning.yaml}
n=${3:-20}
first=${4:-1}
out=${5:-$(mktemp -d)}
extra=("${@:6}")
mkdir -p "$out"
for ((s = first; s < first + n; ++s)); do
  "$exe" commission --scenario "$scenario" --seed "$s" --out "$out/seed$s" --json "$out/seed$s.json" \
    "${extra[@]}" \
    > "$out/seed$s.log" 2>&1 || echo "seed $s: exit $? (see $out/seed$s.log)" >&2
  grep -E "^status" "$out/seed$s.log" | sed "s/^/seed $s: /" >&2 || true
done
python3 - "$out" "$first" "$n" <<'PY'
import json, sys, os
out, first, n = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
runs = [json.load(open(f"{out}/seed{s}.json")) for s in range(first, first + n) if os.path.exists(f"{out}/seed{s}.json")]
if not runs:
    sys.exit("no run wrote its JSON")
print(f"{len(runs)} runs; errors = identified - truth (SI units); coverage = |error| <= 3 sigma")
white = any(r[i].get("white_sigma", r[i]["sigma"]) != r[i]["sigma"] for r in runs for i in range(len(r)))
head = "mean sigma white / sigma" if white else "mean sigma"
cover = "coverage white / sigma" if white else "coverage"
print(f"| {'parameter':28} | {'unit':6} | {'mean |err|':>11} | {'max |err|':>11} | {head:>11} | {cover} | observable |")
print("|" + "---|" * 7)
for i, p in enumerate(runs[0]):
    errs = [abs(r[i]["estimate"] - r[i]["truth"]) for r in runs]
    cols = [[r[i]["sigma"] for r in runs]]
    if white:
        cols.insert(0, [r[i].get("white_sigma", r[i]["sigma"]) for r in runs])
    sig = " / ".join(f"{sum(c)/len(c):.4g}" for c in cols)
    covs = [sum(e <= 3 * s for e, s in zip(errs, c)) / len(runs) for c in cols]
    obs = sum(r[i].get("observable", True) for r in runs)
    print(f"| {p['name']:28} | {p['unit']:6} | {sum(errs)/len(errs):11.4g} | {max(errs):11.4g} | "
          f"{sig:>11} | {' / '.join(f'{c:.2f}' for c in covs):8} | {obs:4d}/{len(runs):<5d} |")
print("(an observable column counts the runs that flagged the parameter observable)")
PY
