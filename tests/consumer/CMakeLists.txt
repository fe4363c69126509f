# A project that uses the *installed* hexapose, as a controller team would:
#   cmake -S tests/consumer -B B -DCMAKE_PREFIX_PATH=<prefix> -DHEXAPOSE_COMPONENT=kinematics \
#         -DCONSUMER_SOURCE=<file.cpp>
# It links only hexapose::<HEXAPOSE_COMPONENT>, found with find_package; nothing from the
# source tree. Run by tests/package/package_test.sh.
cmake_minimum_required(VERSION 3.22)
project(hexapose_consumer LANGUAGES CXX)

set(HEXAPOSE_COMPONENT "kinematics" CACHE STRING "the one hexapose component this consumer asks for")
set(CONSUMER_SOURCE "${CMAKE_CURRENT_SOURCE_DIR}/${HEXAPOSE_COMPONENT}_consumer.cpp" CACHE FILEPATH
    "the program to build against it")

find_package(hexapose 0.2 REQUIRED COMPONENTS ${HEXAPOSE_COMPONENT})

add_executable(consumer "${CONSUMER_SOURCE}")
target_link_libraries(consumer PRIVATE hexapose::${HEXAPOSE_COMPONENT})
