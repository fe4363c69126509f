cmake_minimum_required(VERSION 3.22)
project(hexapose VERSION 0.1.0 LANGUAGES CXX)

# hexapose: TCP pose of a Gough-Stewart hexapod from a platform IMU and strut encoders.
# One library per concern (see ../shared/house-style.md):
#   hexapose::kinematics  Eigen only
#   hexapose::imu         Eigen, GeographicLib (private), Ceres (private, bias fit)
#   hexapose::sim         imu/sim: plant simulation (CVODE), scenarios; uses kinematics + imu
#   hexapose::fusion      joins kinematics and imu
#   hexapose::io          CSV / YAML at the edges, used by apps only

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O2 -DNDEBUG is the configuration every figure in the README was measured with.
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

option(HEXAPOSE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(HEXAPOSE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(HEXAPOSE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(HEXAPOSE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake" /usr/share/cmake/geographiclib)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode kinsol nvecserial sunmatrixdense sunlinsoldense)
find_package(GeographicLib REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(Threads REQUIRED)

include(cmake/HexaposeModule.cmake)

add_subdirectory(kinematics)
add_subdirectory(imu)
add_subdirectory(fusion)
# Modules added by later issues, each in a folder of its own (present or not yet):
#   commission   identification of the machine model (Ceres)          hexapose::commission
#   experiments  simulated experiments joining sim and fusion          hexapose::experiments
#   capi         the C API (hexapose/c_api.h)                          hexapose::capi
foreach(_module commission experiments)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_module}/CMakeLists.txt")
    add_subdirectory(${_module})
  endif()
endforeach()
add_subdirectory(apps)
foreach(_module capi python integrations/linuxcnc)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_module}/CMakeLists.txt")
    add_subdirectory(${_module})
  endif()
endforeach()

if(HEXAPOSE_BUILD_TESTS OR HEXAPOSE_BUILD_BENCHMARKS)
  enable_testing()
  add_subdirectory(tests)
endif()
