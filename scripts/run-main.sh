#!/usr/bin/env bash
# The main job (README): installs what is missing, builds hexapose (-O2 -DNDEBUG) and runs
# the whole pipeline on the simulated machine-tool hexapod (as-built plant that differs from
# its drawing; the estimator gets the drawing's nominal values only):
#   1. a 100 mm TCP move, industrial MEMS IMU: the TCP error table (encoders alone, IMU alone,
#      the per-strut fused estimate), then the same with a navigation-grade IMU;
#   2. the closed loop: the controller applies hexapose's strut corrections in its 1 kHz servo
#      cycle; the true TCP against the commanded one, uncorrected and corrected, on the
#      100 mm move and on the 60 s circular contour that never stops;
#   3. commissioning: identify the machine model (compliance, backlash, IMU calibration) from
#      the 60 s excitation record (commissioning.yaml, its own seed), then the 100 mm move's
#      estimate and both closed loops again with that machine file instead of the drawing.
# Outputs go to out/main/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/install-deps.sh
bash scripts/build.sh build/release -DCMAKE_BUILD_TYPE=Release
hexapose=./build/release/apps/hexapose
$hexapose estimate --scenario config/scenarios/hexapod-100mm.yaml --out out/main/mems --json out/main/mems.json
echo
$hexapose estimate --scenario config/scenarios/hexapod-100mm.yaml \
  --sensor config/sensors/navigation-grade.yaml --out out/main/navigation-grade
echo
$hexapose estimate --scenario config/scenarios/hexapod-100mm.yaml --closed-loop --out out/main/closed-loop-100mm \
  --json out/main/closed-loop-100mm.json
echo
$hexapose estimate --scenario config/scenarios/hexapod-contour.yaml --closed-loop --out out/main/closed-loop-contour \
  --json out/main/closed-loop-contour.json
echo
$hexapose commission --scenario config/scenarios/commissioning.yaml --out out/main/commission \
  --json out/main/commission.json
echo
$hexapose estimate --scenario config/scenarios/hexapod-100mm.yaml --machine out/main/commission/machine.yaml \
  --out out/main/commissioned --json out/main/commissioned.json
echo
$hexapose estimate --scenario config/scenarios/hexapod-100mm.yaml --closed-loop \
  --machine out/main/commission/machine.yaml --out out/main/closed-loop-100mm-commissioned
echo
$hexapose estimate --scenario config/scenarios/hexapod-contour.yaml --closed-loop \
  --machine out/main/commission/machine.yaml --out out/main/closed-loop-contour-commissioned
