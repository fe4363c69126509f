# A navigation-grade six-axis IMU (ring-laser or fibre-optic gyros, servo accelerometers),
# for comparison with the MEMS unit. Not a specific product: rounded values of the class.
name: navigation-grade
kind: six-axis-imu
description: >
  Navigation-grade IMU: accelerometer triad and gyro triad in the IMU frame i, digital
  output, 500 Hz bandwidth.
source: >
  ASSUMPTIONS, typical of navigation-grade (about 1 nmi/h) data sheets, rounded:
  accelerometer noise 10 ug/sqrt(Hz), bias instability 5 ug, residual bias 25 ug, scale
  factor 50 ppm, misalignment 20 ppm; gyro angle random walk 0.002 deg/sqrt(h), bias
  instability 0.005 deg/h, rate random walk 0.001 deg/h/sqrt(h), residual bias 0.01 deg/h,
  scale factor 5 ppm, misalignment 10 ppm. Gauss-Markov correlation time 600 s.
accelerometer:
  bias_ug: [25.0, -20.0, 15.0]
  scale_factor_ppm: [50, -40, 30]
  cross_axis_ppm: [20, -10, 15, 20, -20, 10]
  noise_density_ug_per_rtHz: 10.0
  bias_instability_ug: 5.0
  correlation_time_s: 600.0
  random_walk_ug_per_rts: 0.1
  band_limit_hz: 500.0
  range_g: 20.0
gyroscope:
  bias_deg_h: [0.01, -0.01, 0.008]
  scale_factor_ppm: [5, -5, 4]
  cross_axis_ppm: [10, -10, 8, 10, -6, 5]
  arw_deg_per_rth: 0.002
  bias_instability_deg_h: 0.005
  correlation_time_s: 600.0
  random_walk_deg_h_per_rth: 0.001
  band_limit_hz: 500.0
  range_deg_s: 400.0
