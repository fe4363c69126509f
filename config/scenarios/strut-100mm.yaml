# The paper's single-strut test bed (paper-notes.md, section 4): a 100 mm linear move of one
# strut carriage, laser-interferometer-like truth, motor-side encoder, one Kistler 8304B2
# accelerometer along the axis sampled at 1 kHz, 20 runs.
name: strut-100mm
kind: strut-test-bed
description: >
  100 mm jerk-limited move (up to 1 g, 0.4 m/s) with rest before and after; the strut rings
  at 40 Hz (seen by the laser, not by the encoder); drive vibration near 160 and 270 Hz.
runs: 20
seed: 2003
sensor: ../sensors/kistler-8304b2.yaml
sample_rate_hz: 1000
site: {latitude_deg: 52.94, height_m: 50.0}     # Nottingham
rest_before_s: 0.5
rest_after_s: 1.0
move:
  distance_m: 0.100
  start_m: 0.0
  profile: {shape: jerk_limited, v_max: 0.4, a_max: 10.0, j_max: 250.0}
stroke_m: {min: -0.01, max: 0.20}
carriage: {mass_kg: 4.0, mode_hz: 40.0, damping_ratio: 0.03, servo_bandwidth_hz: 30.0}
vibration:                      # drive vibration, amplitude at peak speed
  - {frequency_hz: 160.0, amplitude_m_s2: 0.5}
  - {frequency_hz: 270.0, amplitude_m_s2: 0.3}
encoder: {resolution_m: 1.0e-6, backlash_m: 20.0e-6}
power_on_s: 7200                # run 1 starts after the 2 h zero-input record
run_interval_s: 60
zero_input: {duration_s: 7200, rate_hz: 1}
integrator: {method: bdf, relative_tolerance: 1.0e-8, absolute_tolerance: 1.0e-10}
