# A 100 mm TCP move of the default machine-tool hexapod with the industrial MEMS IMU on the
# upper platform: the input of the main pipeline (truth pose, encoders, six-axis IMU).
name: hexapod-100mm
kind: hexapod
description: >
  Rest 0.5 s, a 100 mm jerk-limited TCP move along x of b, rest 1.5 s. Struts with a 40 Hz
  lowest structural mode, servo bandwidth 30 Hz, gravity-sag feed-forward.
runs: 1
seed: 2003
geometry: ../hexapods/machine-tool.yaml
sensor: ../sensors/mems-industrial.yaml
sample_rate_hz: 1000
rest_before_s: 0.5
moves:
  - offset_m: [0.100, 0.0, 0.0]
    profile: {shape: jerk-limited, v_max: 0.25, a_max: 3.0, j_max: 60.0}
    dwell_s: 1.5
platform:
  mass_kg: 60.0
  inertia_kg_m2: [2.0, 2.0, 3.5]
  mode_hz: 40.0
  damping_ratio: 0.03
  servo_bandwidth_hz: 30.0
  gravity_compensation: true
encoder: {resolution_m: 1.0e-6, backlash_m: 5.0e-6}
power_on_s: 7200
run_interval_s: 60
zero_input: {duration_s: 7200, rate_hz: 1}
integrator: {method: adams, relative_tolerance: 1.0e-7, absolute_tolerance: 1.0e-9}   # non-stiff: Adams with fixed-point iteration is the fastest here
tool_force:
  - {frequency_hz: 40.0, force_n: [25.0, 0.0, 25.0]}
