# One GoogleTest executable per module folder (tests/<module>/*_test.cpp), with the shared
# helpers of tests/common; one Google Benchmark program per tests/benchmarks/*_benchmark.cpp.
find_package(GTest REQUIRED)
include(GoogleTest)

# tests/common: helpers for every test program (numeric Jacobians, the allocation counter).
# HEXAPOSE_SHARED_DIR: optional third-party records outside the repository (the PEER NGA
# strong-motion files tests/apps/reduce_test.cpp compares with); tests that need it skip with
# a message when it is absent.
set(HEXAPOSE_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
    "Folder with optional external test data (data/peer-nga/); tests needing it skip when absent")
add_library(hexapose_test_common STATIC ${CMAKE_CURRENT_SOURCE_DIR}/common/alloc_counter.cpp)
target_include_directories(hexapose_test_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(hexapose_test_common PUBLIC Eigen3::Eigen)
target_compile_definitions(hexapose_test_common PUBLIC
  HEXAPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HEXAPOSE_SHARED_DIR="${HEXAPOSE_SHARED_DIR}")

if(HEXAPOSE_BUILD_TESTS)
  # Every folder tests/<name>/ with *_test.cpp files is one test program (new folders are
  # picked up on configure); libraries that exist in this configuration are linked.
  file(GLOB _test_dirs LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*")
  set(_optional_libs)
  foreach(_lib hexapose::commission hexapose::experiments hexapose::capi)
    if(TARGET ${_lib})
      list(APPEND _optional_libs ${_lib})
    endif()
  endforeach()
  foreach(module ${_test_dirs})
    if(NOT IS_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/${module}" OR module STREQUAL "common")
      continue()
    endif()
    file(GLOB _tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp")
    if(NOT _tests)
      continue()
    endif()
    add_executable(hexapose_${module}_tests ${_tests})
    target_link_libraries(hexapose_${module}_tests PRIVATE GTest::gtest GTest::gtest_main hexapose_test_common
      hexapose::kinematics hexapose::imu hexapose::imu_fit hexapose::sim hexapose::fusion hexapose::io Ceres::ceres ${_optional_libs})
    if(module STREQUAL "apps")
      add_dependencies(hexapose_apps_tests hexapose)
      target_compile_definitions(hexapose_apps_tests PRIVATE HEXAPOSE_EXE="$<TARGET_FILE:hexapose>")
    endif()
    gtest_discover_tests(hexapose_${module}_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900)
  endforeach()
  # The installed package: consumers, the README's C++ example, the installed binary (label package).
  add_subdirectory(package)
  # fk-bench's peer solvers (issue 3) are tested with the kinematics.
  if(TARGET hexapose_kinematics_tests)
    target_link_libraries(hexapose_kinematics_tests PRIVATE hexapose::fk_peers)
  endif()
endif()

if(HEXAPOSE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB _benchmarks CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/*_benchmark.cpp")
  foreach(_source ${_benchmarks})
    get_filename_component(_name ${_source} NAME_WE)
    add_executable(${_name} ${_source})
    target_link_libraries(${_name} PRIVATE benchmark::benchmark hexapose_test_common
      hexapose::kinematics hexapose::imu hexapose::imu_fit hexapose::sim hexapose::fusion)
    # CI builds every benchmark and runs it briefly, so a broken one fails the run.
    add_test(NAME ${_name}.brief COMMAND ${_name} --benchmark_min_time=0.002)
  endforeach()
endif()
