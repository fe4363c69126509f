# A static dwell of the default machine-tool hexapod with the industrial MEMS IMU: one minute
# at rest, where the encoder reading is constant (its quantisation does not change) and the
# fused pose must not wander around it (issue 8).
name: hexapod-dwell
kind: hexapod
description: >
  Rest 0.5 s, then 60 s at rest at the same pose (a zero move), on the shared machine-tool
  plant of hexapod-100mm (nominal: 40 Hz lowest structural mode, servo bandwidth 30 Hz,
  gravity-sag feed-forward; as built: per-strut stiffness and backlash, CoM offset, IMU
  mount error and time offset).
runs: 1
seed: 2003
plant: ../machines/machine-tool.yaml    # geometry, nominal machine and its as-built truth
sensor: ../sensors/mems-industrial.yaml
sample_rate_hz: 1000
rest_before_s: 0.5
moves:
  - offset_m: [0.0, 0.0, 0.0]
    profile: {shape: jerk_limited, v_max: 0.25, a_max: 3.0, j_max: 60.0}
    dwell_s: 60.0
power_on_s: 7200
run_interval_s: 60
zero_input: {duration_s: 7200, rate_hz: 1}
integrator: {method: adams, relative_tolerance: 1.0e-7, absolute_tolerance: 1.0e-9}   # non-stiff: Adams with fixed-point iteration is the fastest here
