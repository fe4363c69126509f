#!/usr/bin/env bash
# The main job (README): installs what is missing, builds hexapose (-O2 -DNDEBUG) and runs a
# simulated 100 mm move of the default hexapod through the whole pipeline (plant and sensor
# simulation, IMU strapdown, IMU-seeded FK of the encoders, EKF fusion, pose error, strut
# corrections), printing the TCP error table, first with the scenario's industrial MEMS IMU,
# then with a navigation-grade IMU. Outputs go to out/main/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/install-deps.sh
bash scripts/build.sh build/release -DCMAKE_BUILD_TYPE=Release
./build/release/apps/hexapose estimate --scenario config/scenarios/hexapod-100mm.yaml --out out/main/mems
echo
./build/release/apps/hexapose estimate --scenario config/scenarios/hexapod-100mm.yaml \
  --sensor config/sensors/navigation-grade.yaml --out out/main/navigation-grade
