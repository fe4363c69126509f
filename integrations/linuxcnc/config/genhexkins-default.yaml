# genhexkins's default geometry (LinuxCNC genhexkins.h, its HAL pins' defaults) in metres:
# the header's numbers are inches (x 0.0254). genhexkins's base joints coincide in pairs
# (0/5, 1/2, 3/4), which hexapose refuses (joints closer than 1 um); here each pair is split
# by 0.0002 in (5 um) along x, and the test sets genhexkins's pins to the same split values:
# [-22.9501, 13.25, 0] [22.9499, 13.25, 0] [22.9501, 13.25, 0] [-0.0001, -26.5, 0] [0.0001, -26.5, 0] [-22.9499, 13.25, 0]
# Used by the hexaposekins vs genhexkins test with length_scale = 1/0.0254 (inches).
# Home: 20 in above the base.
name: genhexkins-default-split
base_joints:
  - [-0.58293253999999994, 0.33654999999999996, 0]
  - [0.58292745999999995, 0.33654999999999996, 0]
  - [0.58293253999999994, 0.33654999999999996, 0]
  - [-2.5399999999999998e-06, -0.67309999999999992, 0]
  - [2.5399999999999998e-06, -0.67309999999999992, 0]
  - [-0.58292745999999995, 0.33654999999999996, 0]
platform_joints:
  - [-0.025399999999999999, 0.29209999999999997, 0]
  - [0.025399999999999999, 0.29209999999999997, 0]
  - [0.26565859999999997, -0.1240536, 0]
  - [0.24025859999999999, -0.16804639999999998, 0]
  - [-0.24025859999999999, -0.16804639999999998, 0]
  - [-0.26565859999999997, -0.1240536, 0]
strut_length: {min: 0.38100000000000001, max: 1.143}
home_pose: {position: [0.0, 0.0, 0.50800000000000001], rpy_deg: [0, 0, 0]}
