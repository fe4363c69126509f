# A short commissioning excitation for the tests and for development (issue 9): the shared
# machine-tool plant (nominal + as built), about 10 s of multi-axis jerk-limited moves that
# reverse every strut, with rests and two acceleration levels. Not the 60 s commissioning
# scenario (config/scenarios/commissioning.yaml).
name: commission-short
kind: hexapod
description: >
  Out-and-back moves along x, y, z and diagonals with small rotations, rests between them,
  accelerations 2 and 4 m/s^2, on the machine-tool plant.
runs: 1
seed: 9
plant: ../../../config/machines/machine-tool.yaml
sensor: ../../../config/sensors/mems-industrial.yaml
sample_rate_hz: 1000
rest_before_s: 0.5
moves:
  - {offset_m: [0.03, 0.0, 0.0], rpy_deg: [0.0, 0.0, 1.0], profile: {shape: jerk-limited, v_max: 0.2, a_max: 2.0, j_max: 60.0}, dwell_s: 0.3}
  - {offset_m: [-0.05, 0.02, 0.0], rpy_deg: [1.0, 0.0, -1.0], profile: {shape: jerk-limited, v_max: 0.2, a_max: 4.0, j_max: 80.0}, dwell_s: 0.3}
  - {offset_m: [0.02, -0.04, 0.02], rpy_deg: [-1.0, 1.0, 0.0], profile: {shape: jerk-limited, v_max: 0.2, a_max: 2.0, j_max: 60.0}, dwell_s: 0.3}
  - {offset_m: [0.0, 0.03, -0.04], rpy_deg: [0.0, -1.5, 0.5], profile: {shape: jerk-limited, v_max: 0.2, a_max: 4.0, j_max: 80.0}, dwell_s: 0.3}
  - {offset_m: [0.03, 0.0, 0.03], rpy_deg: [1.5, 0.0, 1.0], profile: {shape: jerk-limited, v_max: 0.2, a_max: 2.0, j_max: 60.0}, dwell_s: 0.3}
  - {offset_m: [-0.03, -0.01, -0.01], rpy_deg: [-1.5, 0.5, -1.5], profile: {shape: jerk-limited, v_max: 0.2, a_max: 4.0, j_max: 80.0}, dwell_s: 0.3}
  - {offset_m: [0.0, 0.0, 0.0], rpy_deg: [0.0, 0.0, 0.0], profile: {shape: jerk-limited, v_max: 0.2, a_max: 2.0, j_max: 60.0}, dwell_s: 0.5}
integrator: {method: adams, relative_tolerance: 1.0e-7, absolute_tolerance: 1.0e-9}
