# hexapose machine file (fuzz seed)
format: hexapose-machine-1
mass_over_stiffness: {value: [4.1e-6, 4.1e-6, 4.1e-6, 4.1e-6, 4.1e-6, 4.1e-6], sigma: [1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6], unit: "s^2"}
inertia_over_mass: {value: [0.02, 0.02, 0.03], sigma: [0.01, 0.01, 0.01], unit: "m^2"}
p_p_cg: {value: [0, 0, 0.05], sigma: [0.01, 0.01, 0.01], unit: "m"}
strut_damping: {value: [1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4], sigma: [1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4], unit: "s"}
backlash: {value: [5e-6, 5e-6, 5e-6, 5e-6, 5e-6, 5e-6], sigma: [2e-6, 2e-6, 2e-6, 2e-6, 2e-6, 2e-6], unit: "m"}
accel_bias: {value: [0, 0, 0], sigma: [0.01, 0.01, 0.01], unit: "m/s^2"}
accel_scale_misalignment: {value: [1, 0, 0, 0, 1, 0, 0, 0, 1], sigma: [1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3], unit: "1"}
gyro_bias: {value: [0, 0, 0], sigma: [1e-4, 1e-4, 1e-4], unit: "rad/s"}
gyro_scale_misalignment: {value: [1, 0, 0, 0, 1, 0, 0, 0, 1], sigma: [1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3], unit: "1"}
imu_mount_rotation: {value: [0, 0, 0], sigma: [1e-3, 1e-3, 1e-3], unit: "rad"}
imu_lever_arm: {value: [0, 0, 0.02], sigma: [1e-3, 1e-3, 1e-3], unit: "m"}
time_offset: {value: 0.0, sigma: 1e-4, unit: "s"}
sag_feed_forward: {mass: 60.0, stiffness: 1.47e7}
