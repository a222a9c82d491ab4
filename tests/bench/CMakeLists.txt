# Tests of the bench, the pictures and the procedural sphere (bench/,
# src/render, src/gen/procedural_mesh.cpp). Speed is never
# asserted: the bench is run on tiny scenes for the shape and consistency of
# its output only.
add_executable(rtaccel_bench_tests
  bench_test.cpp
  render_test.cpp
  procedural_mesh_test.cpp
  line_chart_test.cpp
  animation_test.cpp
  embree_forms_test.cpp
  goal_test.cpp
  builders_test.cpp
  html_report_test.cpp
)
target_link_libraries(rtaccel_bench_tests PRIVATE rtaccel_bench rtaccel_render rtaccel_io GTest::gtest_main)
# The end-to-end cases run the rtaccel binary.
target_compile_definitions(rtaccel_bench_tests PRIVATE RTACCEL_CLI_PATH="$<TARGET_FILE:rtaccel_cli>")
add_dependencies(rtaccel_bench_tests rtaccel_cli)
rtaccel_set_warnings(rtaccel_bench_tests)
gtest_discover_tests(rtaccel_bench_tests
  DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS bench TIMEOUT 300)
