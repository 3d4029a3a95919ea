# Find module for OpenSubdiv: Debian 12's OpenSubdivTargets.cmake names static archives the
# package does not ship, so find_package(OpenSubdiv CONFIG) aborts. See ../shared/docs/stack.md.
# Provides OpenSubdiv::osdCPU (upstream's target name).
find_path(OpenSubdiv_INCLUDE_DIR opensubdiv/far/topologyRefiner.h)
find_library(OpenSubdiv_LIBRARY NAMES osdCPU)
if(OpenSubdiv_INCLUDE_DIR AND EXISTS "${OpenSubdiv_INCLUDE_DIR}/opensubdiv/version.h")
  file(STRINGS "${OpenSubdiv_INCLUDE_DIR}/opensubdiv/version.h" _osd_ver
       REGEX "#define OPENSUBDIV_VERSION_NUMBER")
  if(_osd_ver MATCHES "\"([0-9]+)\\.([0-9]+)\\.([0-9]+)\"")
    set(OpenSubdiv_VERSION "${CMAKE_MATCH_1}.${CMAKE_MATCH_2}.${CMAKE_MATCH_3}")
  else()
    file(STRINGS "${OpenSubdiv_INCLUDE_DIR}/opensubdiv/version.h" _osd_ver2
         REGEX "#define OPENSUBDIV_VERSION ")
    if(_osd_ver2 MATCHES "v([0-9]+)_([0-9]+)_([0-9]+)")
      set(OpenSubdiv_VERSION "${CMAKE_MATCH_1}.${CMAKE_MATCH_2}.${CMAKE_MATCH_3}")
    endif()
  endif()
endif()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenSubdiv
  REQUIRED_VARS OpenSubdiv_LIBRARY OpenSubdiv_INCLUDE_DIR
  VERSION_VAR OpenSubdiv_VERSION)
if(OpenSubdiv_FOUND AND NOT TARGET OpenSubdiv::osdCPU)
  add_library(OpenSubdiv::osdCPU SHARED IMPORTED)
  set_target_properties(OpenSubdiv::osdCPU PROPERTIES
    IMPORTED_LOCATION "${OpenSubdiv_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${OpenSubdiv_INCLUDE_DIR}")
endif()
