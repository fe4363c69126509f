# The machine-tool hexapod as one physical machine: every hexapod scenario of this machine
# names this file (`plant: ../machines/machine-tool.yaml`), so a machine file identified on
# the commissioning run applies to all of them. SI units throughout (kg, m, s, N, rad).
#
# nominal:  what a user knows from the drawing, the data sheets and the controller's
#           configuration. The estimator, the commissioning start and the correction law
#           may use these values only (sim::HexapodScenario::nominal()).
# as_built: how the real machine differs: the simulator's truth, never read by an estimator.
#           Every key is optional (absent = as drawn).
name: machine-tool
kind: hexapod-machine
description: >
  The default machine-tool hexapod (0.5 m base, 0.3 m platform) carrying a 60 kg spindle
  platform on six ball-screw struts with a 40 Hz lowest mode, as built: struts within
  +-20 % of the nominal stiffness, the spindle's centre of mass 45 mm off the platform
  origin, 2-8 um backlash per strut, the IMU a few mrad and mm off its drawing and 0.35 ms late.
geometry: ../hexapods/machine-tool.yaml      # joints, stroke, home pose, nominal IMU mount T_p_i, TCP
nominal:
  mass_kg: 60.0                       # moving mass carried by the struts [kg]
  inertia_kg_m2: [2.0, 2.0, 3.5]      # principal moments about the CoM, axes of p [kg m^2]
  mode_hz: 40.0                       # lowest structural mode at home [Hz]: sets the one nominal strut stiffness
  damping_ratio: 0.03                 # of that mode [-]: sets the one nominal strut damping
  servo_bandwidth_hz: 30.0            # strut position servo (first order) [Hz]
  encoder: {resolution_m: 1.0e-6, backlash_m: 5.0e-6}   # data sheet: count [m], drive play [m]
  sag_feed_forward:                   # the controller's gravity-sag feed-forward, as configured
    enabled: true
    mass_kg: 60.0                     # [kg] (default: nominal mass_kg)
    # stiffness_n_per_m: ...          # [N/m] (default: the nominal strut stiffness from mode_hz)
as_built:
  mass_kg: 61.8                       # true moving mass [kg] (spindle, cables, coolant)
  inertia_kg_m2: [2.12, 1.93, 3.61]   # true principal moments about the true CoM, axes of p [kg m^2]
  p_p_cg_m: [0.018, -0.024, 0.035]    # true centre of mass in p [m] (drawing: the origin)
  strut_stiffness_factors: [1.14, 0.87, 1.06, 0.92, 1.18, 0.83]   # k_k / k_nominal [-], within +-20 %
  strut_damping_factors: [1.10, 0.90, 1.25, 0.80, 1.00, 1.15]     # c_k / c_nominal [-]
  backlash_m: [3.2e-6, 6.5e-6, 2.4e-6, 7.6e-6, 4.8e-6, 5.5e-6]    # play of each strut's drive [m]
  imu_mount_rotation_rad: [1.4e-3, -2.1e-3, 0.9e-3]   # true IMU axes = R_p_i Exp(this) [rad, rotation vector]
  imu_lever_arm_error_m: [1.6e-3, -2.2e-3, 1.1e-3]    # true p_p_i - nominal p_p_i [m]
  imu_time_offset_s: 3.5e-4           # the IMU sample stamped t measures the motion at t - 0.35 ms [s]
