# Installs this build tree into a scratch prefix, builds examples/ against it
# as a separate project with find_package(rtaccel), and runs the program.
# ctest runs after the build, so everything the install copies exists.
if(NOT TARGET rtaccel_io)
  message(STATUS "rtaccel: consumer test skipped (needs RTACCEL_BUILD_TOOLS)")
  return()
endif()

set(_consumer_cxx_flags "")
set(_consumer_link_flags "")
if(RTACCEL_SANITIZE)
  # The installed static libraries hold ASan/UBSan calls: the consumer must
  # compile and link with the same runtimes.
  set(_consumer_cxx_flags "-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined")
  set(_consumer_link_flags "-fsanitize=address,undefined")
endif()

add_test(NAME consumer.install_and_build
  COMMAND ${CMAKE_COMMAND}
    -DRTACCEL_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DEXAMPLE_SOURCE_DIR=${PROJECT_SOURCE_DIR}/examples
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
    -DCONFIG=$<CONFIG>
    -DGENERATOR=${CMAKE_GENERATOR}
    -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    "-DCXX_FLAGS=${_consumer_cxx_flags}"
    "-DLINK_FLAGS=${_consumer_link_flags}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(consumer.install_and_build PROPERTIES
  LABELS consumer
  TIMEOUT 900)
