#!/usr/bin/env bash
# The main job (README): installs what is missing, builds hexapose (-O2 -DNDEBUG) and runs a
# simulated 100 mm move of the default hexapod through the whole pipeline, printing the
# error table. Outputs go to out/main/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/install-deps.sh
bash scripts/build.sh build/release -DCMAKE_BUILD_TYPE=Release
mkdir -p out/main
if ./build/release/apps/hexapose --help | grep -q '^  estimate'; then
  ./build/release/apps/hexapose estimate --scenario config/scenarios/hexapod-100mm.yaml --out out/main
else
  ./build/release/apps/hexapose ik --poses config/examples/move-100mm-poses.csv --out out/main/lengths.csv
  ./build/release/apps/hexapose fk --lengths out/main/lengths.csv --out out/main/poses.csv
  echo "main: 100 mm move, IK then FK of every row: see out/main/poses.csv (status, iterations, residual)"
fi
