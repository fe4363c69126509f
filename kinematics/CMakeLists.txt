# hexapose::lie: the header-only Lie-group core (kinematics/include/hexapose/lie/, Eigen only),
# an interface target of its own so that imu uses it without knowing kinematics. Installed as
# the component `lie` (its headers sit in kinematics/include, so that folder is what it ships).
add_library(hexapose_lie INTERFACE)
add_library(hexapose::lie ALIAS hexapose_lie)
target_include_directories(hexapose_lie INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(hexapose_lie INTERFACE Eigen3::Eigen)
target_compile_features(hexapose_lie INTERFACE cxx_std_20)
hexapose_install_module(lie PACKAGES "Eigen3 3.4 NO_MODULE")

hexapose_module(NAME kinematics PUBLIC_LIBS hexapose::lie)
hexapose_install_module(kinematics DEPENDS lie PACKAGES "Eigen3 3.4 NO_MODULE")
add_subdirectory(peers)
