# Kistler 8304B2 single-axis capacitive accelerometer as used on the paper's strut test bed
# (Gao, Webb, Gindy 2003, Table 1 and equation (2); summarised in paper-notes.md).
name: kistler-8304b2
kind: single-axis-accelerometer
description: >
  One-axis accelerometer on the strut carriage, sensitive axis along the strut (x of its
  case; y horizontal, z up), read by a 16-bit data-acquisition card at 1 kHz.
source: >
  DATASHEET / PAPER TABLE 1: range +-2 g, zero-g output 2.5 V, sensitivity 1000 mV/g,
  resolution 140 ug, frequency response 0-300 Hz, transverse sensitivity < 1 %, 16-bit A/D.
  PAPER EQUATION (2): zero-input output y(t) = 2.37575 V + 0.00978 V exp(-t / 25418.26 s)
  (fitted over 2 h at 1 sample/s).
  ASSUMPTIONS (not in the paper, chosen to be plausible for the class): the 140 ug
  resolution is the rms noise over the 300 Hz band, so the white-noise density is
  140 / sqrt(300) = 8.1 ug/sqrt(Hz); transverse sensitivity 0.5 % on each transverse axis
  (the datasheet bound is 1 %); scale-factor error 0.1 %; A/D input range 0-5 V; a
  0.05 deg mounting tilt about y; a Gauss-Markov bias instability of 20 ug with a 300 s
  correlation time and a bias random walk of 1 ug/sqrt(s) (the paper's e(t) residual is
  "stationary", so both are kept small).
accelerometer:
  range_g: 2.0
  scale_factor_percent: 0.1
  cross_axis_percent: [0.5, 0.5]      # [s_y, s_z] of equation (1)
  mount_misalignment_deg: [0.0, 0.05, 0.0]
  noise_density_ug_per_rtHz: 8.1
  bias_instability_ug: 20.0
  correlation_time_s: 300.0
  random_walk_ug_per_rts: 1.0
  band_limit_hz: 300.0
  voltage:
    zero_output_v: 2.5
    sensitivity_v_per_g: 1.0
    adc_bits: 16
    adc_range_v: [0.0, 5.0]
  switch_on_drift:                    # equation (2): the zero-input output voltage
    c0_v: 2.37575
    c1_v: 0.00978
    time_constant_s: 25418.26
