# I/O tests: .rays/.hits files, mesh import/export and scene files.
add_executable(rtaccel_io_tests
  ray_files_test.cpp
  mesh_import_test.cpp
  mesh_import_malformed_test.cpp
  mesh_import_fuzz_test.cpp
  scene_file_test.cpp
)
target_link_libraries(rtaccel_io_tests PRIVATE rtaccel_io GTest::gtest_main)
rtaccel_set_warnings(rtaccel_io_tests)
gtest_discover_tests(rtaccel_io_tests DISCOVERY_TIMEOUT 60)
