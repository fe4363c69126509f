cmake_minimum_required(VERSION 3.24)  # find_package(... GLOBAL)
project(hexapose VERSION 0.2.0 LANGUAGES CXX)
include(GNUInstallDirs)

# hexapose: TCP pose of a Gough-Stewart hexapod from a platform IMU and strut encoders.
# One library per concern (one CMake package component each, cmake/HexaposeModule.cmake):
#   hexapose::kinematics  Eigen only
#   hexapose::imu         Eigen, GeographicLib (private)
#   hexapose::imu_fit     imu/fit: the paper's bias-drift fit (Ceres, private)
#   hexapose::sim         imu/sim: plant simulation (CVODE), scenarios; uses kinematics + imu
#   hexapose::fusion      joins kinematics and imu
#   hexapose::io          CSV / YAML at the edges, used by apps only

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# Tests, benchmarks, warnings and the build type are hexapose's own business: a project that
# adds hexapose with add_subdirectory/FetchContent keeps its own flags and builds no tests.
option(HEXAPOSE_BUILD_TESTS "Build the GoogleTest suites" ${PROJECT_IS_TOP_LEVEL})
option(HEXAPOSE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(HEXAPOSE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
# The libFuzzer targets of tests/fuzz in this same tree (clang only; implies HEXAPOSE_SANITIZE),
# so one sanitizer build serves both the test suites and the fuzz targets (scripts/run-tests.sh).
# libFuzzer's coverage instrumentation goes only on what the fuzzers exercise (tests/fuzz).
option(HEXAPOSE_FUZZ "Build the libFuzzer targets (tests/fuzz; clang, ASan + UBSan)" OFF)
if(HEXAPOSE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HEXAPOSE_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  set(HEXAPOSE_SANITIZE ON CACHE BOOL "" FORCE)
endif()
option(BUILD_SHARED_LIBS "Build the hexapose libraries as shared libraries" OFF)

if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  # -O2 -DNDEBUG is the configuration every figure in the README was measured with.
  set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
  add_compile_options(-Wall -Wextra -Wpedantic)
  # The installed binary and tests find the shared libraries beside them.
  if(BUILD_SHARED_LIBS AND NOT DEFINED CMAKE_INSTALL_RPATH)
    set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  endif()
endif()
if(HEXAPOSE_SANITIZE)
  # UndefinedBehaviorSanitizer without the five checks that instrument every pointer and memory
  # access (alignment, null, object-size, pointer-overflow, vptr): AddressSanitizer already
  # reports such accesses (out of bounds, null, use after free), the code casts no byte buffers
  # and has two small virtual interfaces, and Eigen asserts its own alignment in this Debug tree.
  # They were all of UBSan's compile cost (clang 14 -O1, load ~4.5, CPU: identify.cpp 73.6 s
  # with them, 50.0 s without, 49.4 s under ASan alone; pose_corrector_test.cpp 17.3 -> 12.7 s).
  # The arithmetic checks stay: signed overflow, shifts, float-cast overflow, integer division
  # by zero, bool and enum loads, array bounds, unreachable and missing return.
  set(_ubsan_skip -fno-sanitize=alignment,null,object-size,pointer-overflow,vptr)
  add_compile_options(-fsanitize=address,undefined ${_ubsan_skip} -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined ${_ubsan_skip})
  # Under -fsanitize=address Eigen's aligned_malloc switches to its hand-made path (a header
  # before each block), while the distribution's static libceres.a, built without the
  # sanitizer, carries out-of-line copies that call plain malloc. The linker keeps one copy of
  # each inline function for the whole binary, so a matrix could be allocated by one and freed
  # by the other (heap-buffer-overflow in handmade_aligned_free; fk-bench and allan under ASan
  # after a link-order change). glibc's and ASan's malloc are 16-byte aligned: say so, and every
  # object agrees.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
# The allocation-free tests wrap a control cycle in Eigen::internal::set_is_malloc_allowed(false),
# which exists only where EIGEN_RUNTIME_NO_MALLOC is defined, and Eigen checks only the code
# compiled with it: so it is defined for every translation unit of this build when tests or
# benchmarks are built, and never in the exported interface (a consumer's Eigen stays untouched).
if(PROJECT_IS_TOP_LEVEL AND (HEXAPOSE_BUILD_TESTS OR HEXAPOSE_BUILD_BENCHMARKS))
  add_compile_definitions(EIGEN_RUNTIME_NO_MALLOC)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

# Only Eigen is needed by everything; each module looks for the rest itself (GLOBAL, so that
# targets added later, tests and the apps see the imported targets too):
#   imu: GeographicLib   imu/fit, kinematics/peers: Ceres   imu/sim, kinematics/peers: SUNDIALS
#   apps: yaml-cpp, CLI11
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)  # for test and tool programs; no library links it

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
if(HEXAPOSE_FUZZ)
  add_subdirectory(tests/fuzz)  # after apps/: fuzz_cli takes the `hexapose` target's sources
endif()

# The package: hexaposeConfig.cmake with one component per installed module, pkg-config
# files, the shipped config/ and the plot scripts under share/hexapose/.
hexapose_install_package()
add_subdirectory(cmake/pkgconfig)
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hexapose/config)
install(DIRECTORY apps/plots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hexapose/plots FILES_MATCHING PATTERN "*.py")
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/hexapose OPTIONAL)
