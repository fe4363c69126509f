# hexapose::fk_peers: the forward-kinematics solvers fk-bench compares hexapose's Newton with
# (Ceres, KINSOL, Eigen's MINPACK hybrj, the roll/pitch/yaw Newton of CNC hexapod modules) and
# the benchmark harness itself. A target of its own so that hexapose::kinematics stays Eigen-only;
# internal to the hexapose binary and the tests (static, not installed).
find_package(Ceres 2.1 REQUIRED GLOBAL)
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS kinsol nvecserial sunmatrixdense sunlinsoldense GLOBAL)
hexapose_module(NAME fk_peers STATIC PUBLIC_LIBS hexapose::kinematics
  PRIVATE_LIBS Ceres::ceres SUNDIALS::kinsol SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)
