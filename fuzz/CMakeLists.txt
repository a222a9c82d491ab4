# libFuzzer targets (docs/fuzzing.md). Configure with clang and
# -DRTACCEL_FUZZ=ON; scripts/fuzz.sh (make fuzz) does that and runs them.
#
# The fuzz targets link -fsanitize=fuzzer,address,undefined. The libraries
# they exercise (rtaccel, rtaccel_io) are compiled with coverage
# instrumentation (fuzzer-no-link) and the same sanitizers, so the fuzzer is
# guided by, and checks, the library code, not only the harness. Assimp and
# oneTBB are the system's prebuilt libraries: not instrumented.

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RTACCEL_FUZZ needs clang's libFuzzer, but the C++ compiler is ${CMAKE_CXX_COMPILER_ID} "
                      "(${CMAKE_CXX_COMPILER}); configure with CXX=clang++ (scripts/fuzz.sh does)")
endif()
if(NOT TARGET rtaccel_io)
  message(FATAL_ERROR "RTACCEL_FUZZ needs the I/O library: configure with RTACCEL_BUILD_TOOLS=ON")
endif()

include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer,address,undefined")
check_cxx_source_compiles([[
  #include <cstddef>
  #include <cstdint>
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }
]] RTACCEL_HAVE_LIBFUZZER)
unset(CMAKE_REQUIRED_FLAGS)
if(NOT RTACCEL_HAVE_LIBFUZZER)
  message(FATAL_ERROR "clang cannot link -fsanitize=fuzzer,address,undefined: the libFuzzer/sanitizer runtime "
                      "is missing (Debian: apt-get install libclang-rt-14-dev)")
endif()

set(RTACCEL_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
foreach(library rtaccel rtaccel_io)
  target_compile_options(${library} PRIVATE -fsanitize=fuzzer-no-link ${RTACCEL_FUZZ_SANITIZERS})
  # Whatever links an instrumented library needs the sanitizer runtimes.
  target_link_options(${library} INTERFACE -fsanitize=address,undefined)
endforeach()

function(rtaccel_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES;DEFINITIONS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${RTACCEL_FUZZ_SANITIZERS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer ${RTACCEL_FUZZ_SANITIZERS})
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES})
  target_compile_definitions(${name} PRIVATE ${ARG_DEFINITIONS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  rtaccel_set_warnings(${name})
endfunction()

rtaccel_add_fuzzer(fuzz_rays_reader SOURCES fuzz_rays_reader.cpp scratch_file.cpp LIBRARIES rtaccel_io)
rtaccel_add_fuzzer(fuzz_hits_reader SOURCES fuzz_hits_reader.cpp scratch_file.cpp LIBRARIES rtaccel_io)
foreach(format obj ply off)
  rtaccel_add_fuzzer(fuzz_mesh_import_${format}
    SOURCES fuzz_mesh_import.cpp scratch_file.cpp
    LIBRARIES rtaccel_io
    DEFINITIONS RTACCEL_FUZZ_MESH_EXTENSION=".${format}")
endforeach()
rtaccel_add_fuzzer(fuzz_build_trace SOURCES fuzz_build_trace.cpp fuzz_scene.cpp LIBRARIES rtaccel)
rtaccel_add_fuzzer(fuzz_scene_build SOURCES fuzz_scene_build.cpp LIBRARIES rtaccel)
rtaccel_add_fuzzer(fuzz_structure_load SOURCES fuzz_structure_load.cpp LIBRARIES rtaccel)
# fuzz_structure_load calls the loader's internal checksum (src/bvh/wide_serialize.hpp).
target_include_directories(fuzz_structure_load PRIVATE ${PROJECT_SOURCE_DIR}/src)

# The seed-corpus generator (not a fuzzer; run by hand, see docs/fuzzing.md).
add_executable(fuzz_make_seeds make_seeds.cpp fuzz_scene.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE rtaccel_io)
target_include_directories(fuzz_make_seeds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
rtaccel_set_warnings(fuzz_make_seeds)

set(RTACCEL_FUZZ_TARGETS fuzz_rays_reader fuzz_hits_reader fuzz_mesh_import_obj fuzz_mesh_import_ply
    fuzz_mesh_import_off fuzz_build_trace fuzz_scene_build)
add_custom_target(fuzz_targets DEPENDS ${RTACCEL_FUZZ_TARGETS})
