# libembree3.so.3 implemented on rtaccel's structures (issue 6). Built against
# the system's public Embree 3 header, which is a build dependency only; the
# library lives in the build tree (${CMAKE_BINARY_DIR}/compat) and is never
# installed, so it can't shadow the system's libembree3.
find_path(RTACCEL_EMBREE3_INCLUDE_DIR embree3/rtcore.h)
if(NOT RTACCEL_EMBREE3_INCLUDE_DIR)
  message(STATUS "rtaccel: embree3/rtcore.h not found (Debian: libembree-dev); skipping compat/embree3")
  return()
endif()

add_library(rtaccel_embree3 SHARED
  errors.cpp
  device.cpp
  buffer.cpp
  geometry.cpp
  geometry_buffers.cpp
  transform.cpp
  scene.cpp
  scene_build.cpp
  user_geometry.cpp
  ray_queries.cpp
  ray_streams.cpp
  interpolate.cpp
  point_queries.cpp
  unsupported.cpp
)
target_include_directories(rtaccel_embree3 SYSTEM PRIVATE ${RTACCEL_EMBREE3_INCLUDE_DIR})
target_include_directories(rtaccel_embree3 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# RTC_EXPORT_API turns the header's RTC_API into extern "C" with default
# visibility; everything else is hidden, --exclude-libs keeps the static
# rtaccel library's symbols out of the dynamic symbol table, and the version
# script drops the standard library's template instances. Real Embree's
# rtc* symbols carry no version (objdump -T shows "Base"), so neither do ours.
target_compile_definitions(rtaccel_embree3 PRIVATE RTC_EXPORT_API)
set_target_properties(rtaccel_embree3 PROPERTIES
  OUTPUT_NAME embree3
  VERSION 3.13.5
  SOVERSION 3
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/compat)
target_link_options(rtaccel_embree3 PRIVATE -Wl,--exclude-libs,ALL
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map)
set_property(TARGET rtaccel_embree3 APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/exports.map)
if(NOT RTACCEL_SANITIZE)
  # Every symbol resolved at link time (the sanitizer runtimes resolve theirs late).
  target_link_options(rtaccel_embree3 PRIVATE -Wl,--no-undefined)
endif()
target_link_libraries(rtaccel_embree3 PRIVATE rtaccel TBB::tbb)
rtaccel_set_warnings(rtaccel_embree3)
