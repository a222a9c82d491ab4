# Issue 6's checks of compat/embree3 (our libembree3.so.3) against real Embree:
# Embree's own embree_verify and tutorials (Debian: embree-tools) run on our
# library, judged against real Embree in the same run. See docs/embree-compat.md.
if(NOT TARGET rtaccel_embree3)
  message(STATUS "rtaccel: compat/embree3 not built, no Embree compatibility tests")
  return()
endif()
find_program(RTACCEL_EMBREE_VERIFY embree_verify)
if(NOT RTACCEL_EMBREE_VERIFY)
  message(STATUS "rtaccel: embree_verify not found, no Embree compatibility tests (Debian: embree-tools)")
  return()
endif()
find_program(RTACCEL_BASH bash REQUIRED)
get_filename_component(embree_tools_dir ${RTACCEL_EMBREE_VERIFY} DIRECTORY)

# The picture comparison tool, and a check that it can tell pictures apart.
add_executable(rtaccel_image_diff image_diff.cpp tga_image.cpp)
rtaccel_set_warnings(rtaccel_image_diff)
add_test(NAME embree_compat.image_diff_selftest
  COMMAND ${RTACCEL_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/image_diff_selftest.sh
          $<TARGET_FILE:rtaccel_image_diff> ${CMAKE_CURRENT_BINARY_DIR}/work/image_diff_selftest)
set_tests_properties(embree_compat.image_diff_selftest PROPERTIES LABELS embree_compat TIMEOUT 60)

set(compat_lib_dir $<TARGET_FILE_DIR:rtaccel_embree3>)
set(compat_work ${CMAKE_CURRENT_BINARY_DIR}/work)
# The runners find Embree's programs on PATH (embree-tools installs them in
# /usr/bin); the ISA prefix picks one copy of embree_verify's tests.
set(compat_env "COMPAT_ISA=AVX2")

# The sanitizer build: our .so is instrumented, Embree's programs are not, so
# the ASan and UBSan runtimes are preloaded into the processes that use our
# library (the runners never preload them into real Embree's). Only the cases
# marked "sanitize" run there: ASan slows the library several times over and
# the whole selection would not fit the CI budget (docs/embree-compat.md).
if(RTACCEL_SANITIZE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so
                  OUTPUT_VARIABLE ubsan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT IS_ABSOLUTE "${asan_runtime}" OR NOT IS_ABSOLUTE "${ubsan_runtime}")
    message(STATUS "rtaccel: sanitizer runtimes not found, no Embree compatibility tests in this build")
    return()
  endif()
  list(APPEND compat_env "COMPAT_PRELOAD=${asan_runtime}:${ubsan_runtime}")
endif()

function(rtaccel_compat_test name timeout)
  add_test(NAME embree_compat.${name} COMMAND ${ARGN})
  set_tests_properties(embree_compat.${name} PROPERTIES
    LABELS embree_compat TIMEOUT ${timeout} ENVIRONMENT "${compat_env}")
endfunction()

# What the .so offers: every rtc* function of the headers, the soname.
rtaccel_compat_test(exports 60
  ${RTACCEL_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.sh
  $<TARGET_FILE:rtaccel_embree3> ${CMAKE_CXX_COMPILER} ${RTACCEL_EMBREE3_INCLUDE_DIR})

# The programs under test load our library, and the check can tell.
rtaccel_compat_test(loads_our_library 60
  ${RTACCEL_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/check_loaded_library.sh
  ${compat_lib_dir} ${compat_work}/loads_our_library)

# The case lists are read at configure time; editing them re-runs CMake.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/verify_selection.txt ${CMAKE_CURRENT_SOURCE_DIR}/tutorial_cases.txt)

# Lines "NAME FLAGS..." of a case list: the names, those marked "sanitize" only
# in the sanitizer build. flags_column is FLAGS's field number (1-based).
function(rtaccel_compat_cases file flags_column out_var)
  file(STRINGS ${file} lines REGEX "^[a-z]")
  set(names)
  math(EXPR flags_index "${flags_column} - 1")
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "[ \t]+" ";" fields "${line}")
    list(GET fields 0 case_name)
    list(GET fields ${flags_index} flags)
    if(NOT RTACCEL_SANITIZE OR flags STREQUAL "sanitize")
      list(APPEND names ${case_name})
    endif()
  endforeach()
  set(${out_var} ${names} PARENT_SCOPE)
endfunction()

# One test per embree_verify group, so a failure names its group.
rtaccel_compat_cases(${CMAKE_CURRENT_SOURCE_DIR}/verify_selection.txt 2 verify_groups)
foreach(group IN LISTS verify_groups)
  rtaccel_compat_test(verify.${group} 900
    ${RTACCEL_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/run_verify_group.sh
    ${compat_lib_dir} ${group} ${compat_work}/verify/${group})
endforeach()

# One test per tutorial picture; a tutorial missing from this machine's
# embree-tools is left out with a message.
rtaccel_compat_cases(${CMAKE_CURRENT_SOURCE_DIR}/tutorial_cases.txt 4 tutorial_cases)
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/tutorial_cases.txt tutorial_lines REGEX "^[a-z]")
foreach(case_name IN LISTS tutorial_cases)
  foreach(line IN LISTS tutorial_lines)
    string(REGEX REPLACE "[ \t]+" ";" fields "${line}")
    list(GET fields 0 line_name)
    if(line_name STREQUAL case_name)
      list(GET fields 4 program)
    endif()
  endforeach()
  if(NOT EXISTS ${embree_tools_dir}/${program})
    message(STATUS "rtaccel: Embree tutorial ${program} not found, embree_compat.tutorial.${case_name} left out")
    continue()
  endif()
  rtaccel_compat_test(tutorial.${case_name} 300
    ${RTACCEL_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/run_tutorial_case.sh
    ${compat_lib_dir} ${case_name} ${compat_work}/tutorial/${case_name} $<TARGET_FILE:rtaccel_image_diff>)
endforeach()

# Our own scenes through the Embree API (masks in merged static geometry,
# filters, quads, instances, user geometry, refit), printed by a program
# built against real Embree and run on both libraries; the texts must match.
find_package(embree 3 QUIET)
if(TARGET embree)
  function(rtaccel_compat_probe name source)
    add_executable(rtaccel_compat_${name} ${source})
    target_link_libraries(rtaccel_compat_${name} PRIVATE embree)
    rtaccel_set_warnings(rtaccel_compat_${name})
    rtaccel_compat_test(${name} 120
      ${RTACCEL_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/run_probe.sh
      ${compat_lib_dir} $<TARGET_FILE:rtaccel_compat_${name}> ${compat_work}/${name})
  endfunction()
  rtaccel_compat_probe(probe compat_probe.cpp)
  # Point queries: closest points through rtcPointQuery, each answer also
  # checked against the probe's own brute force.
  rtaccel_compat_probe(point_query_probe point_query_probe.cpp)
endif()
