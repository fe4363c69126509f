# Finds GeographicLib (Debian's libgeographiclib-dev ships no CMake config, only a find
# module outside CMake's search path) and provides the imported target
# GeographicLib::GeographicLib. Used by the build (imu) and by the installed hexaposeConfig.cmake;
# sets GeographicLib_FOUND. Give GeographicLib_ROOT or CMAKE_PREFIX_PATH for another install.
if(TARGET GeographicLib::GeographicLib)
  set(GeographicLib_FOUND TRUE)
  return()
endif()
find_path(GeographicLib_INCLUDE_DIR GeographicLib/Config.h)
find_library(GeographicLib_LIBRARY NAMES GeographicLib)
mark_as_advanced(GeographicLib_INCLUDE_DIR GeographicLib_LIBRARY)
if(GeographicLib_INCLUDE_DIR AND GeographicLib_LIBRARY)
  add_library(GeographicLib::GeographicLib UNKNOWN IMPORTED)
  set_target_properties(GeographicLib::GeographicLib PROPERTIES
    IMPORTED_LOCATION "${GeographicLib_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${GeographicLib_INCLUDE_DIR}")
  set(GeographicLib_FOUND TRUE)
else()
  set(GeographicLib_FOUND FALSE)
endif()
