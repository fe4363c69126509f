# Module and package helpers of hexapose.
#
# hexapose_module(NAME <name> [STATIC] [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
#   Builds <name>/src/*.cpp into the library hexapose_<name> with the alias hexapose::<name>;
#   <name>/include is the public face, <name>/src stays private. The library is static, or
#   shared with BUILD_SHARED_LIBS=ON (STATIC forces static: internal targets never installed).
#   It needs C++20 publicly (std::span in the headers).
#
# hexapose_install_module(<name> [COMPONENT <component>] [DEPENDS <component>...]
#                         [PACKAGES "<find_package args>"...] [PRIVATE_PACKAGES "<args>"...]
#                         [INCLUDE_DIRS <dir>...] [TARGETS <target>...])
#   Installs the library hexapose_<name> (plus any extra TARGETS of the same component) and
#   its public headers (<module dir>/include/, or the given INCLUDE_DIRS, each copied whole
#   into <prefix>/include), exports it as hexapose::<name> in
#   lib/cmake/hexapose/hexapose-<component>-targets.cmake, and registers the component (default:
#   <name>) for hexaposeConfig.cmake:
#     DEPENDS           the other hexapose components its targets link (publicly or privately);
#                       find_package(hexapose COMPONENTS <component>) loads them first.
#     PACKAGES          each one quoted string of find_package arguments for a dependency in
#                       the public link interface or the public headers (e.g. "Eigen3 3.4 NO_MODULE").
#     PRIVATE_PACKAGES  dependencies linked privately: a consumer needs them only when the
#                       libraries are static ($<LINK_ONLY:...> in the link interface), so the
#                       config looks for them only in a static build. "GeographicLib" uses the
#                       finder hexapose ships (cmake/hexapose-find-geographiclib.cmake).
#   Call it in the module's CMakeLists.txt after hexapose_module(), e.g. for a module that
#   appears later:
#     hexapose_module(NAME commission PUBLIC_LIBS hexapose::fusion PRIVATE_LIBS Ceres::ceres)
#     hexapose_install_module(commission DEPENDS fusion PRIVATE_PACKAGES "Ceres 2.1")
#   A component with no targets of its own is not possible; every component is one export set.
#
# hexapose_install_package()
#   Called once at the end of the top-level CMakeLists.txt: writes and installs
#   hexaposeConfig.cmake, hexaposeConfigVersion.cmake and the component table.

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(HEXAPOSE_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/hexapose"
    CACHE STRING "Where hexaposeConfig.cmake is installed (relative to the prefix)")

function(hexapose_module)
  cmake_parse_arguments(M "STATIC" "NAME" "PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  file(GLOB _sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
  if(NOT _sources)
    message(FATAL_ERROR "module ${M_NAME} has no sources under ${CMAKE_CURRENT_SOURCE_DIR}/src")
  endif()
  if(M_STATIC)
    add_library(hexapose_${M_NAME} STATIC ${_sources})
  else()
    add_library(hexapose_${M_NAME} ${_sources})
  endif()
  add_library(hexapose::${M_NAME} ALIAS hexapose_${M_NAME})
  target_include_directories(hexapose_${M_NAME}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(hexapose_${M_NAME} PUBLIC ${M_PUBLIC_LIBS} PRIVATE ${M_PRIVATE_LIBS})
  target_compile_features(hexapose_${M_NAME} PUBLIC cxx_std_20)
  set_target_properties(hexapose_${M_NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

function(hexapose_install_module name)
  cmake_parse_arguments(I "" "COMPONENT" "DEPENDS;PACKAGES;PRIVATE_PACKAGES;INCLUDE_DIRS;TARGETS" ${ARGN})
  if(I_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "hexapose_install_module(${name}): unknown arguments ${I_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT I_COMPONENT)
    set(I_COMPONENT ${name})
  endif()
  set(_target hexapose_${name})
  if(NOT TARGET ${_target})
    message(FATAL_ERROR "hexapose_install_module(${name}): no target ${_target}")
  endif()
  get_property(_known GLOBAL PROPERTY HEXAPOSE_COMPONENTS)
  if(I_COMPONENT IN_LIST _known)
    message(FATAL_ERROR "hexapose_install_module(${name}): component ${I_COMPONENT} is installed twice")
  endif()
  if(NOT I_INCLUDE_DIRS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/include")
    set(I_INCLUDE_DIRS "${CMAKE_CURRENT_SOURCE_DIR}/include")
  endif()

  foreach(_t ${_target} ${I_TARGETS})
    if(_t STREQUAL _target)
      set_target_properties(${_t} PROPERTIES EXPORT_NAME ${name})
    endif()
    target_include_directories(${_t} INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  endforeach()
  install(TARGETS ${_target} ${I_TARGETS} EXPORT hexapose-${I_COMPONENT}-targets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  foreach(_dir ${I_INCLUDE_DIRS})
    get_filename_component(_dir "${_dir}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    install(DIRECTORY "${_dir}/" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endforeach()
  install(EXPORT hexapose-${I_COMPONENT}-targets NAMESPACE hexapose::
    DESTINATION ${HEXAPOSE_INSTALL_CMAKEDIR} FILE hexapose-${I_COMPONENT}-targets.cmake)

  set_property(GLOBAL APPEND PROPERTY HEXAPOSE_COMPONENTS ${I_COMPONENT})
  set_property(GLOBAL PROPERTY HEXAPOSE_COMPONENT_${I_COMPONENT}_DEPENDS "${I_DEPENDS}")
  set_property(GLOBAL PROPERTY HEXAPOSE_COMPONENT_${I_COMPONENT}_PACKAGES "${I_PACKAGES}")
  set_property(GLOBAL PROPERTY HEXAPOSE_COMPONENT_${I_COMPONENT}_PRIVATE_PACKAGES "${I_PRIVATE_PACKAGES}")
endfunction()

# One line per component in the installed table: its dependencies and the packages a consumer
# needs for it. Packages are written as bracket arguments, so the spaces inside stay.
function(hexapose_install_package)
  get_property(_components GLOBAL PROPERTY HEXAPOSE_COMPONENTS)
  set(_table "# Generated by hexapose_install_package() (cmake/HexaposeModule.cmake).\n")
  string(APPEND _table "set(hexapose_INSTALLED_COMPONENTS ${_components})\n")
  foreach(_c ${_components})
    get_property(_deps GLOBAL PROPERTY HEXAPOSE_COMPONENT_${_c}_DEPENDS)
    foreach(_d ${_deps})
      if(NOT _d IN_LIST _components)
        message(FATAL_ERROR "hexapose component ${_c} depends on ${_d}, which is not installed")
      endif()
    endforeach()
    get_property(_packages GLOBAL PROPERTY HEXAPOSE_COMPONENT_${_c}_PACKAGES)
    if(NOT BUILD_SHARED_LIBS)
      get_property(_private GLOBAL PROPERTY HEXAPOSE_COMPONENT_${_c}_PRIVATE_PACKAGES)
      list(APPEND _packages ${_private})
    endif()
    string(APPEND _table "set(_hexapose_${_c}_depends ${_deps})\n")
    set(_quoted "")
    foreach(_p ${_packages})
      string(APPEND _quoted " [[${_p}]]")
    endforeach()
    string(APPEND _table "set(_hexapose_${_c}_packages${_quoted})\n")
  endforeach()
  set(_dir "${PROJECT_BINARY_DIR}/package")
  file(WRITE "${_dir}/hexapose-components.cmake" "${_table}")
  configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/hexaposeConfig.cmake.in"
    "${_dir}/hexaposeConfig.cmake" INSTALL_DESTINATION ${HEXAPOSE_INSTALL_CMAKEDIR})
  write_basic_package_version_file("${_dir}/hexaposeConfigVersion.cmake"
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES "${_dir}/hexaposeConfig.cmake" "${_dir}/hexaposeConfigVersion.cmake"
    "${_dir}/hexapose-components.cmake" "${PROJECT_SOURCE_DIR}/cmake/hexapose-find-geographiclib.cmake"
    DESTINATION ${HEXAPOSE_INSTALL_CMAKEDIR})
endfunction()
