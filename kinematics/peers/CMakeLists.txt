# hexapose::fk_peers: the forward-kinematics solvers fk-bench compares hexapose's Newton with
# (Ceres, KINSOL, Eigen's MINPACK hybrj, the roll/pitch/yaw Newton of CNC hexapod modules) and
# the benchmark harness itself. A target of its own so that hexapose::kinematics stays Eigen-only.
hexapose_module(NAME fk_peers PUBLIC_LIBS hexapose::kinematics
  PRIVATE_LIBS Ceres::ceres SUNDIALS::kinsol SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)
