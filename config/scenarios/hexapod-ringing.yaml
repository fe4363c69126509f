# Continuous platform vibration the encoders cannot see (issue 8's ringing record): a cutting
# force on the tool at 40 Hz, the machine's lowest structural mode, while the TCP makes
# hexapod-100mm's 100 mm move. The motor-side encoders follow the servo, not the vibrating
# platform, so their FK misses the vibration; the IMU on the platform measures it. The force
# is the process, not the machine: no estimator is told it, and the strut flex it causes is
# not the inertial flex the machine model predicts.
name: hexapod-ringing
kind: hexapod
description: >
  Rest 0.5 s, a 100 mm jerk-limited TCP move along x of b, rest 1.5 s, with a 40 Hz tool force
  of 25 N amplitude (x, z of b) throughout, on the shared machine-tool plant of hexapod-100mm.
runs: 1
seed: 2027
plant: ../machines/machine-tool.yaml    # geometry, nominal machine and its as-built truth
sensor: ../sensors/mems-industrial.yaml
sample_rate_hz: 1000
rest_before_s: 0.5
moves:
  - offset_m: [0.100, 0.0, 0.0]
    profile: {shape: jerk_limited, v_max: 0.25, a_max: 3.0, j_max: 60.0}
    dwell_s: 1.5
tool_force:
  - {frequency_hz: 40.0, force_n: [25.0, 0.0, 25.0]}    # a cutting force at the tooth-passing frequency [N, in b, at the TCP]
power_on_s: 7200
run_interval_s: 60
zero_input: {duration_s: 7200, rate_hz: 1}
integrator: {method: adams, relative_tolerance: 1.0e-7, absolute_tolerance: 1.0e-9}
