hexapose_module(NAME sim PUBLIC_LIBS hexapose::kinematics hexapose::imu
  PRIVATE_LIBS SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)
