# Scene and ray generator tests (src/gen).
add_executable(rtaccel_gen_tests
  scene_generators_test.cpp
  ray_generators_test.cpp
  subdivided_mesh_test.cpp
)
target_link_libraries(rtaccel_gen_tests PRIVATE rtaccel rtaccel_io GTest::gtest_main)
rtaccel_set_warnings(rtaccel_gen_tests)
gtest_discover_tests(rtaccel_gen_tests DISCOVERY_TIMEOUT 60)
