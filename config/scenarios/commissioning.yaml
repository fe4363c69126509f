# Commissioning run (issue 9): the machine-tool hexapod runs the designed excitation while
# IMU and encoders are recorded; `hexapose commission` identifies the machine file from it.
# 1 s rest, then 59 s of moves written by
#   hexapose excitation --geometry config/hexapods/machine-tool.yaml --duration 59 --out moves.yaml
# (six-axis doublets at 1, 3 and 6 m/s^2, diagonal six-axis moves, a 1.5 s rest at home after
# each block; every strut reverses > 70 times). Same machine as hexapod-100mm: the shared plant file.
name: commissioning
kind: hexapod
description: >
  60 s commissioning excitation of the machine-tool hexapod: rest 1 s, four blocks of
  jerk-limited doublets along and about every axis (levels 1, 3, 6, 1 m/s^2) with
  rests at home between them, on the shared as-built plant.
runs: 1
seed: 4001
plant: ../machines/machine-tool.yaml
sensor: ../sensors/mems-industrial.yaml
sample_rate_hz: 1000
rest_before_s: 1.0
power_on_s: 7200
run_interval_s: 60
zero_input: {duration_s: 7200, rate_hz: 1}
integrator: {method: adams, relative_tolerance: 1.0e-7, absolute_tolerance: 1.0e-9}
moves:
  - position_m: [0.030000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [-0.030000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, -0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.030000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, -0.030000000, 0.650000000]
    rpy_deg: [0.000000000, -0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.680000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.620000000]
    rpy_deg: [0.000000000, -0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [3.000000000, 0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.301147751}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [-3.000000000, -0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.425887234}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.301147751}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 3.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.301147751}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, -3.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.425887234}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.301147751}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 3.000000000]
    profile: {shape: quintic, duration_s: 0.301147751}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, -0.000000000, -3.000000000]
    profile: {shape: quintic, duration_s: 0.425887234}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.301147751}
    dwell_s: 0.150000000
  - position_m: [0.021000000, -0.021000000, 0.671000000]
    rpy_deg: [-2.100000000, 2.100000000, -2.100000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [-0.021000000, 0.021000000, 0.629000000]
    rpy_deg: [2.100000000, -2.100000000, 2.100000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.021000000, 0.021000000, 0.629000000]
    rpy_deg: [2.100000000, -2.100000000, -2.100000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [-0.021000000, -0.021000000, 0.671000000]
    rpy_deg: [-2.100000000, 2.100000000, 2.100000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 1.500000000
  - position_m: [0.030000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 3, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [-0.030000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, -0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 3, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 3, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.030000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 3, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, -0.030000000, 0.650000000]
    rpy_deg: [0.000000000, -0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 3, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 3, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.680000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 3, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.620000000]
    rpy_deg: [0.000000000, -0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 3, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 3, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [3.000000000, 0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.211230702}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [-3.000000000, -0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.266134008}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.211230702}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 3.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.211230702}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, -3.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.266134008}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.211230702}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 3.000000000]
    profile: {shape: quintic, duration_s: 0.211230702}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, -0.000000000, -3.000000000]
    profile: {shape: quintic, duration_s: 0.266134008}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.211230702}
    dwell_s: 0.150000000
  - position_m: [0.021000000, -0.021000000, 0.671000000]
    rpy_deg: [-2.100000000, 2.100000000, -2.100000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 3, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [-0.021000000, 0.021000000, 0.629000000]
    rpy_deg: [2.100000000, -2.100000000, 2.100000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 3, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.021000000, 0.021000000, 0.629000000]
    rpy_deg: [2.100000000, -2.100000000, -2.100000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 3, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [-0.021000000, -0.021000000, 0.671000000]
    rpy_deg: [-2.100000000, 2.100000000, 2.100000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 3, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 3, j_max: 100}
    dwell_s: 1.500000000
  - position_m: [0.030000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 6, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [-0.030000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, -0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 6, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 6, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.030000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 6, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, -0.030000000, 0.650000000]
    rpy_deg: [0.000000000, -0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 6, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 6, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.680000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 6, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.620000000]
    rpy_deg: [0.000000000, -0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 6, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 6, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [3.000000000, 0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.211230702}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [-3.000000000, -0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.266134008}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.211230702}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 3.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.211230702}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, -3.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.266134008}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.211230702}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 3.000000000]
    profile: {shape: quintic, duration_s: 0.211230702}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, -0.000000000, -3.000000000]
    profile: {shape: quintic, duration_s: 0.266134008}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.211230702}
    dwell_s: 0.150000000
  - position_m: [0.021000000, -0.021000000, 0.671000000]
    rpy_deg: [-2.100000000, 2.100000000, -2.100000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 6, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [-0.021000000, 0.021000000, 0.629000000]
    rpy_deg: [2.100000000, -2.100000000, 2.100000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 6, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.021000000, 0.021000000, 0.629000000]
    rpy_deg: [2.100000000, -2.100000000, -2.100000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 6, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [-0.021000000, -0.021000000, 0.671000000]
    rpy_deg: [-2.100000000, 2.100000000, 2.100000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 6, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 6, j_max: 100}
    dwell_s: 1.500000000
  - position_m: [0.030000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [-0.030000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, -0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.030000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, -0.030000000, 0.650000000]
    rpy_deg: [0.000000000, -0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.680000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.620000000]
    rpy_deg: [0.000000000, -0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [3.000000000, 0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.301147751}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [-3.000000000, -0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.425887234}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.301147751}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 3.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.301147751}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, -3.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.425887234}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.301147751}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 3.000000000]
    profile: {shape: quintic, duration_s: 0.301147751}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, -0.000000000, -3.000000000]
    profile: {shape: quintic, duration_s: 0.425887234}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: quintic, duration_s: 0.301147751}
    dwell_s: 0.150000000
  - position_m: [0.021000000, -0.021000000, 0.671000000]
    rpy_deg: [-2.100000000, 2.100000000, -2.100000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [-0.021000000, 0.021000000, 0.629000000]
    rpy_deg: [2.100000000, -2.100000000, 2.100000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.021000000, 0.021000000, 0.629000000]
    rpy_deg: [2.100000000, -2.100000000, -2.100000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [-0.021000000, -0.021000000, 0.671000000]
    rpy_deg: [-2.100000000, 2.100000000, 2.100000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 0.150000000
  - position_m: [0.000000000, 0.000000000, 0.650000000]
    rpy_deg: [0.000000000, 0.000000000, 0.000000000]
    profile: {shape: jerk_limited, v_max: 0.2, a_max: 1, j_max: 100}
    dwell_s: 10.151577185
