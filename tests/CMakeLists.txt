# One GoogleTest executable per module folder (tests/<module>/*_test.cpp), with the shared
# helpers of tests/common; one Google Benchmark program per tests/benchmarks/*_benchmark.cpp.
find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # apps tests parse the JSON outputs
include(GoogleTest)

# tests/common: helpers for every test program (numeric Jacobians, the allocation counter).
# HEXAPOSE_SHARED_DIR: optional third-party records outside the repository (the PEER NGA
# strong-motion files tests/apps/reduce_test.cpp compares with); tests that need it skip with
# a message when it is absent.
set(HEXAPOSE_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
    "Folder with optional external test data (data/peer-nga/); tests needing it skip when absent")
# The allocation counter is the one of the hexapose executable (apps/alloc_count.cpp: new and
# the malloc family); tests/common/alloc_counter.hpp forwards to it. Under the sanitizers it
# still counts operator new in the test programs (HEXAPOSE_ALLOC_COUNT_NEW_UNDER_SANITIZERS).
add_library(hexapose_test_common STATIC ${PROJECT_SOURCE_DIR}/apps/alloc_count.cpp)
target_include_directories(hexapose_test_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(hexapose_test_common PUBLIC Eigen3::Eigen)
target_compile_definitions(hexapose_test_common PRIVATE HEXAPOSE_ALLOC_COUNT_NEW_UNDER_SANITIZERS)
target_compile_definitions(hexapose_test_common PUBLIC
  HEXAPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HEXAPOSE_SHARED_DIR="${HEXAPOSE_SHARED_DIR}")

# The libraries each test folder links: the modules it tests, plus hexapose::io where its tests
# read the shipped config/ files as fixtures (io links what it parses into). A folder not listed
# here links every library, as all folders did before, so a new folder works at once (and
# should then get its own line).
set(_test_libs_kinematics hexapose::kinematics hexapose::fk_peers hexapose::io Ceres::ceres)  # Ceres: ceres::Jet
set(_test_libs_imu hexapose::imu hexapose::imu_fit hexapose::sim hexapose::io)
set(_test_libs_sim hexapose::sim hexapose::io)
set(_test_libs_fusion hexapose::fusion hexapose::sim hexapose::io)
set(_test_libs_soak hexapose::fusion)
set(_test_libs_io hexapose::io)
set(_test_libs_apps hexapose::io nlohmann_json::nlohmann_json)  # fk_bench_test parses the JSON
set(_test_libs_capi hexapose::capi hexapose::io hexapose::experiments)  # experiments: estimate's options, the reference
set(_test_libs_commission hexapose::commission hexapose::io)
set(_test_libs_experiments hexapose::experiments hexapose::imu_fit hexapose::io)  # paper_test: the eq. (2) fit

if(HEXAPOSE_BUILD_TESTS)
  # Every folder tests/<name>/ with *_test.cpp files is one test program (new folders are
  # picked up on configure), linked with its line above. A GoogleTest test whose suite or name
  # contains "Slow" gets the ctest label `slow`, which the sanitizer pass of
  # scripts/run-tests.sh skips (-LE slow).
  file(GLOB _test_dirs LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*")
  set(_all_libs hexapose::kinematics hexapose::imu hexapose::imu_fit hexapose::sim hexapose::fusion hexapose::io
    Ceres::ceres)
  foreach(_lib hexapose::commission hexapose::experiments hexapose::capi hexapose::fk_peers)
    if(TARGET ${_lib})
      list(APPEND _all_libs ${_lib})
    endif()
  endforeach()
  # One precompiled GoogleTest + Eigen header for every suite, built once (it had been built
  # once per suite: ten headers of 10-30 s CPU each per tree). Its owner compiles with the flags
  # every suite shares (the global definitions, the Release -O1 below); a suite's further
  # definitions (its libraries', HEXAPOSE_EXE) do not touch these headers, which GCC and clang
  # both accept (clang refuses only a macro defined differently in header and command line).
  add_library(hexapose_test_pch OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/common/pch_owner.cpp)
  target_link_libraries(hexapose_test_pch PRIVATE GTest::gtest Eigen3::Eigen)
  target_precompile_headers(hexapose_test_pch PRIVATE <gtest/gtest.h> <Eigen/Dense> <string> <vector>)
  target_compile_options(hexapose_test_pch PRIVATE $<$<CONFIG:Release>:-O1>)
  foreach(module ${_test_dirs})
    if(NOT IS_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/${module}" OR module STREQUAL "common")
      continue()
    endif()
    file(GLOB _tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp")
    if(NOT _tests)
      continue()
    endif()
    if(DEFINED _test_libs_${module})
      set(_libs ${_test_libs_${module}})
    else()
      set(_libs ${_all_libs})
    endif()
    add_executable(hexapose_${module}_tests ${_tests})
    target_link_libraries(hexapose_${module}_tests PRIVATE GTest::gtest GTest::gtest_main hexapose_test_common ${_libs})
    # CI time (the test command builds two trees on 2 cores): every suite's TUs share one
    # precompiled GoogleTest + Eigen header, and a Release tree compiles the test code itself at
    # -O1 (the libraries under test stay -O2 -DNDEBUG). Measured on three fusion test TUs (GCC 12,
    # user time, load 8): -O2 14.1-19.8 s, -O1 with the header 8.4-13.7 s.
    target_precompile_headers(hexapose_${module}_tests REUSE_FROM hexapose_test_pch)
    target_compile_options(hexapose_${module}_tests PRIVATE $<$<CONFIG:Release>:-O1>)
    if(module STREQUAL "apps")
      add_dependencies(hexapose_apps_tests hexapose)
      target_compile_definitions(hexapose_apps_tests PRIVATE HEXAPOSE_EXE="$<TARGET_FILE:hexapose>")
    endif()
    gtest_discover_tests(hexapose_${module}_tests TEST_FILTER "-*Slow*" DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900)
    gtest_discover_tests(hexapose_${module}_tests TEST_FILTER "*Slow*" DISCOVERY_TIMEOUT 120
      PROPERTIES TIMEOUT 900 LABELS slow)
  endforeach()
  # fk_peers_test checks the peers' private chart (kinematics/peers/src/chart.hpp) against
  # finite differences.
  target_include_directories(hexapose_kinematics_tests PRIVATE ${PROJECT_SOURCE_DIR}/kinematics/peers/src)
  # The installed package: consumers, the README's C++ example, the installed binary (label package).
  add_subdirectory(package)
endif()

if(HEXAPOSE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB _benchmarks CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/*_benchmark.cpp")
  foreach(_source ${_benchmarks})
    get_filename_component(_name ${_source} NAME_WE)
    add_executable(${_name} ${_source})
    target_link_libraries(${_name} PRIVATE benchmark::benchmark hexapose_test_common
      hexapose::kinematics hexapose::imu hexapose::imu_fit hexapose::sim hexapose::fusion hexapose::io)
    if(TARGET hexapose::experiments)  # closed_loop_benchmark: runClosedLoop
      target_link_libraries(${_name} PRIVATE hexapose::experiments)
    endif()
    # CI builds every benchmark and runs it briefly, so a broken one fails the run.
    add_test(NAME ${_name}.brief COMMAND ${_name} --benchmark_min_time=0.002)
  endforeach()
endif()
