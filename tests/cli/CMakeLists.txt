# End-to-end tests of the rtaccel command line (cli_test.sh), with a small
# helper that reads the files the CLI writes.
find_package(nlohmann_json REQUIRED)
add_executable(rtaccel_cli_check cli_check.cpp)
target_link_libraries(rtaccel_cli_check PRIVATE rtaccel_io nlohmann_json::nlohmann_json)
rtaccel_set_warnings(rtaccel_cli_check)

find_program(RTACCEL_BASH bash REQUIRED)
set(cli_cases
  end_to_end
  hits_agree_uniform
  hits_agree_clustered
  hits_agree_small_leaves
  saved_structure
  help
  error_missing_mesh
  error_malformed_rays
  error_unknown_accel
  error_bad_flag
  error_bad_scene_spec
  error_bad_repeat
  error_bad_threads
  error_bad_build_options
  error_unwritable_output
  scene_trace
  scene_info_render
  error_scene_file
)
foreach(case IN LISTS cli_cases)
  add_test(NAME cli.${case}
    COMMAND ${RTACCEL_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh ${case}
            $<TARGET_FILE:rtaccel_cli> $<TARGET_FILE:rtaccel_cli_check>
            ${CMAKE_CURRENT_BINARY_DIR}/work/${case})
  set_tests_properties(cli.${case} PROPERTIES TIMEOUT 300 LABELS cli)
endforeach()
