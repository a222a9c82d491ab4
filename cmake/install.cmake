# Install rules and the CMake package config, so that another project can
#
#   find_package(rtaccel REQUIRED)
#   target_link_libraries(app PRIVATE rtaccel::rtaccel rtaccel::io)
#
# Layout under the prefix:
#   include/rtaccel/**            core headers (rtaccel::rtaccel)
#   include/rtaccel/io/*.hpp      mesh and ray-file I/O (rtaccel::io)
#   include/rtaccel/gen/*.hpp     procedural scenes and ray sets (rtaccel::io)
#   lib/librtaccel*.a             the libraries (static unless BUILD_SHARED_LIBS)
#   lib/cmake/rtaccel/            rtaccelConfig.cmake, its version file, rtaccelTargets*.cmake
#   bin/rtaccel                   the command-line tool
include(CMakePackageConfigHelpers)

set(RTACCEL_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/rtaccel"
    CACHE STRING "Where rtaccelConfig.cmake is installed, relative to the prefix")

install(TARGETS rtaccel
  EXPORT rtaccelTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# io/ and gen/ belong to rtaccel_io, installed below only where it is built;
# render/ belongs to rtaccel_render, which is internal to the CLI and the bench.
install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/rtaccel"
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h"
  PATTERN "io" EXCLUDE
  PATTERN "gen" EXCLUDE
  PATTERN "render" EXCLUDE)

# The I/O library and the CLI exist only with RTACCEL_BUILD_TOOLS.
set(RTACCEL_CONFIG_HAS_IO OFF)
if(TARGET rtaccel_io)
  set(RTACCEL_CONFIG_HAS_IO ON)
  install(TARGETS rtaccel_io
    EXPORT rtaccelTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/rtaccel/io"
                    "${PROJECT_SOURCE_DIR}/include/rtaccel/gen"
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/rtaccel
    FILES_MATCHING PATTERN "*.hpp")
endif()
if(TARGET rtaccel_cli)
  # Exported as rtaccel::cli, e.g. for add_custom_command in a consumer.
  set_target_properties(rtaccel_cli PROPERTIES EXPORT_NAME cli)
  install(TARGETS rtaccel_cli
    EXPORT rtaccelTargets
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# A static library's private dependencies travel with it as $<LINK_ONLY:...>
# in the export, so the config must find them for the consumer. A shared
# library resolves them itself; the config is then told not to look for them.
get_target_property(_rtaccel_type rtaccel TYPE)
if(_rtaccel_type STREQUAL "STATIC_LIBRARY")
  set(RTACCEL_CONFIG_STATIC ON)
else()
  set(RTACCEL_CONFIG_STATIC OFF)
endif()
unset(_rtaccel_type)
set(RTACCEL_CONFIG_SANITIZE ${RTACCEL_SANITIZE})

install(EXPORT rtaccelTargets
  NAMESPACE rtaccel::
  DESTINATION ${RTACCEL_INSTALL_CMAKEDIR})

configure_package_config_file(
  "${CMAKE_CURRENT_LIST_DIR}/rtaccelConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/rtaccelConfig.cmake"
  INSTALL_DESTINATION ${RTACCEL_INSTALL_CMAKEDIR})
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/rtaccelConfigVersion.cmake"
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMajorVersion)
install(FILES
  "${PROJECT_BINARY_DIR}/rtaccelConfig.cmake"
  "${PROJECT_BINARY_DIR}/rtaccelConfigVersion.cmake"
  DESTINATION ${RTACCEL_INSTALL_CMAKEDIR})
