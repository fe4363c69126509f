#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-2.0-or-later
# A real halrun session with hexapose_corrector (ctest label linuxcnc):
#   1. loading with a missing and with an invalid geometry file fails at load time, naming the
#      file (and the key), and so do a negative process_force_sigma and a band_limit_inverse
#      that is not 0 or 1 (or 1 without a sensor), naming the parameter; the session goes on;
#   2. threads at 1 kHz run streamer -> hexapose_corrector -> sampler over a `hexapose simulate`
#      record (hexapod-100mm, 2000 cycles); hal_replay compares every captured sample with the
#      same C API calls made on the same record (corrections and fused pose within 1e-9 m and
#      1e-9 rad, status and FK iterations equal) and prints the thread function time p99; the
#      capture is also compared with `hexapose estimate` on the same files (estimate.csv); the
#      component runs with band_limit_inverse=1 (the replay and estimate with it too:
#      --band-limit-inverse), so the parameter is accepted and reaches the corrector;
# The component is copied into LinuxCNC's module directory (rtapi_app loads modules from there
# only); exit code 77 (skipped) when that directory is not writable.
#   3. hexaposekins loads in the same session where genhexkins would (loadrt), with its pins.
# Usage: halrun_corrector_test.sh HEXAPOSE_EXE HAL_REPLAY_EXE hexapose_corrector.so MODULE_DIR SOURCE_DIR [hexaposekins.so]
set -euo pipefail
hexapose=$1 replay=$2 module=$3 moddir=$4 src=$5 kins=${6:-}
rows=2000
length_scale=1e9   # nm: halsampler prints 6 decimals, so the capture resolves 1e-15 m
angle_scale=1e9    # nrad
band_limit_inverse=1   # the component, the replay and estimate all undo the sensor's 200 Hz band limit

if [ ! -w "$moddir" ]; then
  echo "SKIP: $moddir is not writable; install hexapose_corrector.so there to run this test"
  exit 77
fi
work=$(mktemp -d /tmp/hexapose-halrun.XXXXXX)
chmod 777 "$work"
trap 'rm -rf "$work"' EXIT
# The component reads its files as the fallback user, who may not reach into the clone (a
# root-only 0700 directory such as mktemp -d makes): give it copies in the session's directory.
geometry=$work/machine-tool.yaml
sensor=$work/mems-industrial.yaml
cp "$src/config/hexapods/machine-tool.yaml" "$geometry"
cp "$src/config/sensors/mems-industrial.yaml" "$sensor"
chmod a+r "$geometry" "$sensor"
cp "$module" "$moddir/hexapose_corrector.so"
if [ -n "$kins" ]; then cp "$kins" "$moddir/hexaposekins.so"; fi
# POSIX non-realtime as root needs a fallback user and a FIFO path that user can write
if [ "$(id -u)" = 0 ]; then export RTAPI_UID=$(id -u nobody); fi
export RTAPI_FIFO_PATH=$work/rtapi_fifo

"$hexapose" simulate --scenario "$src/config/scenarios/hexapod-100mm.yaml" --out "$work/sim" > "$work/simulate.log"
run=$work/sim/run-01
"$replay" stream "$run/imu.csv" "$run/encoders.csv" "$run/commanded.csv" "$geometry" $length_scale $angle_scale $rows \
  "$work/stream.txt"
rows=$(wc -l < "$work/stream.txt")

sed 's/strut_length:/strut_lenght:/' "$geometry" > "$work/bad-geometry.yaml"
printf '#!/bin/sh\nexec halstreamer < %s\n' "$work/stream.txt" > "$work/feed.sh"
printf '#!/bin/sh\nexec halsampler -n %d > %s\n' "$rows" "$work/sampled.txt" > "$work/capture.sh"
chmod +x "$work/feed.sh" "$work/capture.sh"
{
  echo "loadrt hexapose_corrector geometry=$work/missing.yaml"
  echo "loadrt hexapose_corrector geometry=$work/bad-geometry.yaml"
  echo "loadrt hexapose_corrector geometry=$geometry process_force_sigma=-3"
  echo "loadrt hexapose_corrector geometry=$geometry sensor=$sensor band_limit_inverse=yes"
  echo "loadrt hexapose_corrector geometry=$geometry band_limit_inverse=1"
  echo "loadrt hexapose_corrector geometry=$geometry sensor=$sensor rate_hz=1000 band_limit_inverse=$band_limit_inverse length_scale=$length_scale angle_scale=$angle_scale"
  echo "loadrt threads name1=servo period1=1000000"
  echo "loadrt streamer depth=$((rows + 16)) cfg=ffffffffffffffffff"
  echo "loadrt sampler depth=$((rows + 16)) cfg=ffffffffffffsss"
  echo "addf streamer.0 servo"
  echo "addf hexapose-corrector.update servo"
  echo "addf sampler.0 servo"
  for k in 0 1 2 3 4 5; do echo "net joint$k streamer.0.pin.$k hexapose-corrector.joint.$k.fb"; done
  k=6; for a in ax ay az wx wy wz; do echo "net imu-$a streamer.0.pin.$k hexapose-corrector.imu.$a"; k=$((k + 1)); done
  for a in x y z a b c; do echo "net cmd-$a streamer.0.pin.$k hexapose-corrector.cmd.$a"; k=$((k + 1)); done
  for k in 0 1 2 3 4 5; do echo "net corr$k hexapose-corrector.correction.$k sampler.0.pin.$k"; done
  k=6; for a in x y z a b c; do echo "net pose-$a hexapose-corrector.pose.$a sampler.0.pin.$k"; k=$((k + 1)); done
  echo "net status hexapose-corrector.status sampler.0.pin.12"
  echo "net fk-iter hexapose-corrector.fk-iterations sampler.0.pin.13"
  echo "net time hexapose-corrector.update.time sampler.0.pin.14"
  echo "loadusr -w $work/feed.sh"
  echo "start"
  echo "loadusr -w $work/capture.sh"
  echo "stop"
  echo "show pin hexapose-corrector.update"
  if [ -n "$kins" ]; then
    echo "loadrt hexaposekins geometry=$geometry length_scale=1000"
    echo "show pin hexaposekins"
  fi
  echo "show param hexapose-corrector.update"
} > "$work/session.hal"
# -k: keep going after the five failing loads (that the session stays usable is the point)
timeout 240 halrun -k -f "$work/session.hal" > "$work/halrun.log" 2>&1 || true
grep -v "fallback_uid" "$work/halrun.log" | sed 's/^/halrun: /' | head -40

status=0
if ! grep -q "hexapose_corrector: $work/missing.yaml" "$work/halrun.log"; then
  echo "FAIL: the missing geometry's load error does not name the file"; status=1
fi
if ! grep -q "hexapose_corrector: $work/bad-geometry.yaml:[0-9]*: key 'strut_lenght'" "$work/halrun.log"; then
  echo "FAIL: the invalid geometry's load error does not name the file, line and key"; status=1
fi
if ! grep -q "hexapose_corrector: parameter process_force_sigma: expected a number >= 0 N, got '-3'" "$work/halrun.log"; then
  echo "FAIL: a negative process_force_sigma is not refused by name"; status=1
fi
if ! grep -q "hexapose_corrector: parameter band_limit_inverse: expected 0 or 1 (1 needs sensor=), got 'yes'" "$work/halrun.log"; then
  echo "FAIL: band_limit_inverse=yes is not refused by name"; status=1
fi
if ! grep -q "hexapose_corrector: parameter band_limit_inverse: expected 0 or 1 (1 needs sensor=), got '1'" "$work/halrun.log"; then
  echo "FAIL: band_limit_inverse=1 without sensor= is not refused by name"; status=1
fi
if [ ! -s "$work/sampled.txt" ]; then
  echo "FAIL: nothing captured (the session did not stay usable after the failed loads?)"; exit 1
fi
if [ -n "$kins" ] && ! grep -q "hexaposekins.last-iterations" "$work/halrun.log"; then
  echo "FAIL: hexaposekins did not load in halrun"; status=1
fi
"$replay" compare "$work/stream.txt" "$work/sampled.txt" "$geometry" "$sensor" 1000 $length_scale $angle_scale 1000000 \
  $band_limit_inverse || status=1
"$hexapose" estimate --imu "$run/imu.csv" --encoders "$run/encoders.csv" --commanded "$run/commanded.csv" \
  --sensor "$sensor" --geometry "$geometry" $([ "$band_limit_inverse" = 1 ] && echo --band-limit-inverse) --out "$work/est" > "$work/estimate.log" || { cat "$work/estimate.log"; status=1; }
"$replay" compare-estimate "$work/sampled.txt" "$work/est/estimate.csv" $length_scale $angle_scale || status=1
exit $status
