# A six-axis MEMS IMU of the common industrial class (the grade of a data-sheet "industrial"
# or "tactical-lite" part). Not a specific product: rounded values typical of that class.
name: mems-industrial
kind: six-axis-imu
description: >
  Six-axis MEMS IMU on the hexapod's upper platform: accelerometer and gyro triads in the
  IMU frame i, 16-bit digital output, internal low-pass at 200 Hz.
source: >
  ASSUMPTIONS, each typical of industrial MEMS data sheets (orders of magnitude, rounded):
  accelerometer noise 60 ug/sqrt(Hz), in-run bias instability 15 ug, residual bias after
  factory calibration ~2 mg, scale factor 0.1 %, axis misalignment 0.05 % (cross-axis),
  range +-8 g, 16-bit (0.24 mg step); gyro angle random walk 0.15 deg/sqrt(h), in-run bias
  instability 3 deg/h, rate random walk 2 deg/h/sqrt(h), residual bias 0.05 deg/s, range
  +-500 deg/s, 16-bit (0.015 deg/s step). Bias instabilities are modelled as first-order
  Gauss-Markov processes with a 100 s correlation time.
accelerometer:
  bias_mg: [2.0, -1.5, 1.0]
  scale_factor_ppm: [1000, -800, 600]
  cross_axis_percent: [0.05, -0.03, 0.02, 0.05, -0.04, 0.03]
  noise_density_ug_per_rtHz: 60.0
  bias_instability_ug: 15.0
  correlation_time_s: 100.0
  random_walk_ug_per_rts: 2.0
  band_limit_hz: 200.0
  range_g: 8.0
  quantisation_mg: 0.244
gyroscope:
  bias_deg_s: [0.05, -0.03, 0.02]
  scale_factor_ppm: [1000, 1000, -1000]
  cross_axis_percent: [0.05, 0.05, -0.05, 0.03, 0.02, -0.04]
  arw_deg_per_rth: 0.15
  bias_instability_deg_h: 3.0
  correlation_time_s: 100.0
  random_walk_deg_h_per_rth: 2.0
  band_limit_hz: 200.0
  range_deg_s: 500.0
  quantisation_deg_s: 0.0153
