# pkg-config files for the two components a controller links without CMake:
#   pkg-config --cflags --libs hexapose-kinematics   (Eigen only)
#   pkg-config --cflags --libs hexapose-fusion       (+ imu, GeographicLib when static)
# imu links GeographicLib privately: a static libhexapose_imu.a needs it on every link line
# (Libs), a shared one only for `pkg-config --static` (Libs.private).
if(BUILD_SHARED_LIBS)
  set(HEXAPOSE_PC_FUSION_STATIC_LIBS "")
  set(HEXAPOSE_PC_FUSION_PRIVATE_LIBS "-lGeographicLib")
else()
  set(HEXAPOSE_PC_FUSION_STATIC_LIBS "-lGeographicLib")
  set(HEXAPOSE_PC_FUSION_PRIVATE_LIBS "")
endif()
# Relocatable: the prefix is found from the .pc file's own folder, so `cmake --install --prefix P`
# to any P works.
file(RELATIVE_PATH HEXAPOSE_PC_UP "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
foreach(_pc hexapose-kinematics hexapose-fusion)
  configure_file(${_pc}.pc.in ${PROJECT_BINARY_DIR}/package/${_pc}.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/package/${_pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()
