# A general 6-6 Gough-Stewart geometry: joints at irregular angles and radii and NOT
# coplanar on either side (z offsets of several cm), so no special-case simplification of
# the forward kinematics applies. Used by tests and by fk-bench's assembly-mode count.
name: general-hexapod
base_joints:        # B_k in b [m]
  - [0.506672, -0.116975, 0.000000]
  - [0.465426, 0.065411, 0.030000]
  - [-0.133057, 0.533663, -0.020000]
  - [-0.358363, 0.334179, 0.050000]
  - [-0.354276, -0.366863, 0.010000]
  - [-0.103477, -0.448210, -0.040000]
platform_joints:    # P_k in p [m]
  - [0.247577, -0.186563, 0.020000]
  - [0.194222, 0.187558, -0.030000]
  - [0.079834, 0.320198, 0.040000]
  - [-0.282567, 0.065236, 0.000000]
  - [-0.248639, -0.076017, -0.050000]
  - [0.071984, -0.311798, 0.030000]
strut_length: {min: 0.55, max: 1.15}
home_pose: {position: [0.01, -0.02, 0.78], rpy_deg: [2.0, -1.5, 3.0]}
imu: {position: [0.01, 0.0, 0.03], rpy_deg: [0, 0, 90]}
tcp: {position: [0.0, 0.02, -0.12]}
site: {latitude_deg: 52.94, height_m: 50.0}
