# hexapose_module(NAME <name> [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
# Builds <name>/src/*.cpp into the library hexapose_<name> with the alias hexapose::<name>;
# <name>/include is the public face, <name>/src stays private.
function(hexapose_module)
  cmake_parse_arguments(M "" "NAME" "PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  file(GLOB _sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
  if(NOT _sources)
    message(FATAL_ERROR "module ${M_NAME} has no sources under ${CMAKE_CURRENT_SOURCE_DIR}/src")
  endif()
  add_library(hexapose_${M_NAME} STATIC ${_sources})
  add_library(hexapose::${M_NAME} ALIAS hexapose_${M_NAME})
  target_include_directories(hexapose_${M_NAME}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(hexapose_${M_NAME} PUBLIC ${M_PUBLIC_LIBS} PRIVATE ${M_PRIVATE_LIBS})
  set_target_properties(hexapose_${M_NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
