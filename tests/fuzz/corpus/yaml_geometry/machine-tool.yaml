# Default machine-tool hexapod (the default geometry of every hexapose subcommand).
# Joints in pairs: base pairs centred on 0/120/240 deg (+-10 deg) on a 0.5 m radius, platform
# pairs on 60/180/300 deg (+-20 deg) on a 0.3 m radius; strut k joins neighbouring joints.
# Same numbers as hexapose::defaultMachineToolGeometry(). Units: m, deg where the key says so.
name: machine-tool-hexapod
base_joints:        # B_k in b [m], k = 1..6
  - [0.492404, -0.086824, 0.000000]
  - [0.492404, 0.086824, 0.000000]
  - [-0.171010, 0.469846, 0.000000]
  - [-0.321394, 0.383022, 0.000000]
  - [-0.321394, -0.383022, 0.000000]
  - [-0.171010, -0.469846, 0.000000]
platform_joints:    # P_k in p [m], k = 1..6
  - [0.229813, -0.192836, 0.000000]
  - [0.229813, 0.192836, 0.000000]
  - [0.052094, 0.295442, 0.000000]
  - [-0.281908, 0.102606, 0.000000]
  - [-0.281908, -0.102606, 0.000000]
  - [0.052094, -0.295442, 0.000000]
strut_length: {min: 0.60, max: 1.10}          # [m]
home_pose: {position: [0.0, 0.0, 0.80], rpy_deg: [0, 0, 0]}
imu: {position: [0.0, 0.0, 0.02], rpy_deg: [0, 0, 0]}   # i in p
tcp: {position: [0.0, 0.0, -0.15]}                       # in p
site: {latitude_deg: 52.94, height_m: 50.0}             # Nottingham, where the paper's test bed stood
