find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode nvecserial sunmatrixdense sunlinsoldense GLOBAL)
hexapose_module(NAME sim PUBLIC_LIBS hexapose::kinematics hexapose::imu
  PRIVATE_LIBS SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)
hexapose_install_module(sim DEPENDS kinematics imu
  PRIVATE_PACKAGES "SUNDIALS 6.4 COMPONENTS cvode nvecserial sunmatrixdense sunlinsoldense")
