# Every rtaccel accelerator against Intel Embree 3 on the same triangles and
# rays: an independent oracle for hits, distances, barycentrics and occlusion.
find_package(embree 3 QUIET)
if(NOT embree_FOUND OR NOT TARGET embree)
  message(STATUS "rtaccel: Embree 3 not found, the Embree oracle test is not built (Debian: libembree-dev)")
  return()
endif()
if(NOT TARGET rtaccel_io)
  message(STATUS "rtaccel: the Embree oracle test needs the scene and ray generators (RTACCEL_BUILD_TOOLS)")
  return()
endif()
message(STATUS "rtaccel: Embree ${embree_VERSION} found, building rtaccel_embree_tests")

add_executable(rtaccel_embree_tests embree_agreement_test.cpp)
# An imported target's include directories are SYSTEM already: Embree's
# headers are kept out of -Werror.
target_link_libraries(rtaccel_embree_tests PRIVATE rtaccel rtaccel_io embree GTest::gtest_main)
rtaccel_set_warnings(rtaccel_embree_tests)
gtest_discover_tests(rtaccel_embree_tests
  DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS embree TIMEOUT 600)
