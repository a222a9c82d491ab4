find_package(GTest REQUIRED)
include(GoogleTest)

# Core structure tests: every accelerator against naive, hand-built cases.
add_executable(rtaccel_core_tests
  core/geometry_test.cpp
  core/mesh_test.cpp
  core/hand_built_cases_test.cpp
  core/agreement_test.cpp
  core/bvh_structure_test.cpp
  core/grid_test.cpp
  core/leak_test.cpp
  core/precision_test.cpp
  core/degenerate_input_test.cpp
  core/sah_builders_test.cpp
  core/spatial_split_test.cpp
  core/wide_bvh_test.cpp
  core/collapse_plan_test.cpp
  core/ordered_batch_test.cpp
  core/saved_structure_test.cpp
  core/morton_builder_test.cpp
  core/compact_bvh_test.cpp
  core/closest_point_test.cpp
  core/all_hits_test.cpp
  core/scene_test.cpp
  core/refit_test.cpp
  core/hit_filter_test.cpp
  core/scene_update_test.cpp
)
target_link_libraries(rtaccel_core_tests PRIVATE rtaccel rtaccel_io GTest::gtest_main)
# ordered_batch_test checks the batch ordering of src/bvh/ray_order.hpp, an
# internal header.
target_include_directories(rtaccel_core_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
# The real closed meshes of the leak test (scripts/fetch-meshes.sh); found
# from the source tree, not the working directory. Skipped where absent.
target_compile_definitions(rtaccel_core_tests PRIVATE
  RTACCEL_TEST_MESH_DIR="${PROJECT_SOURCE_DIR}/cache/meshes")
# Under a sanitizer the degenerate-input cases use smaller pile sizes (never
# the million-at-one-point case, which must stay a million).
if(RTACCEL_SANITIZE)
  target_compile_definitions(rtaccel_core_tests PRIVATE RTACCEL_TEST_UNDER_SANITIZER=1)
endif()
rtaccel_set_warnings(rtaccel_core_tests)
gtest_discover_tests(rtaccel_core_tests DISCOVERY_TIMEOUT 60)

# Concurrent tracing, in its own small executable so that the ThreadSanitizer
# build (scripts/test-tsan.sh) compiles only this. It runs in every suite.
add_executable(rtaccel_concurrency_tests core/concurrency_test.cpp)
target_link_libraries(rtaccel_concurrency_tests PRIVATE rtaccel rtaccel_io GTest::gtest_main)
rtaccel_set_warnings(rtaccel_concurrency_tests)
gtest_discover_tests(rtaccel_concurrency_tests DISCOVERY_TIMEOUT 60)

add_subdirectory(io)
add_subdirectory(gen)
add_subdirectory(cli)
add_subdirectory(bench)
add_subdirectory(consumer)
add_subdirectory(embree)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/embree_compat/CMakeLists.txt)
  add_subdirectory(embree_compat)
endif()

# The Python module's pytest suite, run by the interpreter it was built for.
if(RTACCEL_PYTHON_BUILT)
  execute_process(COMMAND ${RTACCEL_PYTHON_EXECUTABLE} -c "import pytest" RESULT_VARIABLE pytest_probe ERROR_QUIET)
  if(pytest_probe EQUAL 0)
    add_test(NAME python.pytest
             COMMAND ${RTACCEL_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python.pytest PROPERTIES
      ENVIRONMENT "PYTHONPATH=${RTACCEL_PYTHON_MODULE_DIR};RTACCEL_TEST_MESH_DIR=${PROJECT_SOURCE_DIR}/cache/meshes"
      LABELS python)
    add_test(NAME python.example
             COMMAND ${RTACCEL_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/cast_rays.py sphere:4)
    set_tests_properties(python.example PROPERTIES
      ENVIRONMENT "PYTHONPATH=${RTACCEL_PYTHON_MODULE_DIR}" PASS_REGULAR_EXPRESSION "rays, [1-9][0-9]* hits"
      LABELS python)
  else()
    message(STATUS "rtaccel: no Python tests (${RTACCEL_PYTHON_EXECUTABLE} lacks pytest: apt-get install python3-pytest)")
  endif()
endif()
