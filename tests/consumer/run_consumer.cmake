# cmake -P script behind the consumer test (see CMakeLists.txt beside it).
# Inputs: RTACCEL_BINARY_DIR, EXAMPLE_SOURCE_DIR, WORK_DIR, CONFIG, GENERATOR,
# MAKE_PROGRAM, CXX_COMPILER, CXX_FLAGS, LINK_FLAGS.
cmake_minimum_required(VERSION 3.20)

set(prefix "${WORK_DIR}/prefix")
set(build "${WORK_DIR}/build")
if(NOT CONFIG)
  set(CONFIG Release)
endif()

function(run_step what)
  execute_process(COMMAND ${ARGN}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer: ${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(step_output "${out}${err}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

# 1. Install.
run_step("install" ${CMAKE_COMMAND} --install "${RTACCEL_BINARY_DIR}" --prefix "${prefix}" --config "${CONFIG}")
foreach(f
    include/rtaccel/accelerator.hpp
    include/rtaccel/geometry.hpp
    include/rtaccel/mesh.hpp
    include/rtaccel/io/mesh_import.hpp
    include/rtaccel/io/ray_files.hpp
    include/rtaccel/gen/scene_generators.hpp
    include/rtaccel/gen/ray_generators.hpp
    bin/rtaccel)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "consumer: the install lacks ${f}")
  endif()
endforeach()
# Headers private to the libraries, and those of the uninstalled render library.
foreach(f
    include/rtaccel/bvh/top_down_builder.hpp
    include/rtaccel/bvh/build_input.hpp
    include/rtaccel/io/detail
    include/rtaccel/gen/random.hpp
    include/rtaccel/render)
  if(EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "consumer: the install holds ${f}, which is not public")
  endif()
endforeach()
file(GLOB_RECURSE config_files "${prefix}/*/rtaccelConfig.cmake")
list(LENGTH config_files n)
if(NOT n EQUAL 1)
  message(FATAL_ERROR "consumer: expected one rtaccelConfig.cmake under ${prefix}, found: ${config_files}")
endif()

# 2. Configure and build examples/ against the install only.
set(configure_args
  -S "${EXAMPLE_SOURCE_DIR}" -B "${build}" -G "${GENERATOR}"
  "-DCMAKE_BUILD_TYPE=${CONFIG}"
  "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}"
  "-DCMAKE_PREFIX_PATH=${prefix}"
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
if(MAKE_PROGRAM)
  list(APPEND configure_args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()
if(CXX_FLAGS)
  list(APPEND configure_args "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}")
endif()
if(LINK_FLAGS)
  list(APPEND configure_args "-DCMAKE_EXE_LINKER_FLAGS=${LINK_FLAGS}")
endif()
run_step("configure examples/" ${CMAKE_COMMAND} ${configure_args})

file(STRINGS "${build}/CMakeCache.txt" found_dir REGEX "^rtaccel_DIR:")
string(REGEX REPLACE "^[^=]*=" "" found_dir "${found_dir}")
file(REAL_PATH "${found_dir}" found_dir)
file(REAL_PATH "${prefix}" real_prefix)
string(FIND "${found_dir}" "${real_prefix}/" at)
if(NOT at EQUAL 0)
  message(FATAL_ERROR "consumer: found rtaccel at ${found_dir}, not in ${prefix}")
endif()

run_step("build examples/" ${CMAKE_COMMAND} --build "${build}" --config "${CONFIG}" -j 2)
find_program(trace_mesh trace_mesh PATHS "${build}" "${build}/${CONFIG}" NO_DEFAULT_PATH REQUIRED)

# 3. Run it. A closed box: every one of the four rays must hit it.
file(WRITE "${WORK_DIR}/box.obj" [=[
# unit box, 12 triangles
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
f 1 3 2
f 1 4 3
f 5 6 7
f 5 7 8
f 1 2 6
f 1 6 5
f 4 8 7
f 4 7 3
f 1 5 8
f 1 8 4
f 2 3 7
f 2 7 6
]=])
run_step("trace_mesh box.obj" "${trace_mesh}" "${WORK_DIR}/box.obj")
message(STATUS "trace_mesh box.obj:\n${step_output}")
string(REGEX MATCHALL "hit triangle [0-9]+ at t=0\\.5," box_hits "${step_output}")
list(LENGTH box_hits n)
if(NOT n EQUAL 4)
  message(FATAL_ERROR "consumer: expected 4 hits at t=0.5 on the box, got ${n}")
endif()

# A generated scene: the rays cross 200k triangles in the unit cube.
run_step("trace_mesh uniform:200000" "${trace_mesh}" "uniform:200000:7")
message(STATUS "trace_mesh uniform:200000:7:\n${step_output}")
string(REGEX MATCHALL "hit triangle" scene_hits "${step_output}")
list(LENGTH scene_hits n)
if(n LESS 1)
  message(FATAL_ERROR "consumer: no ray hit the generated scene")
endif()
message(STATUS "consumer: OK (${n} of 4 rays hit the generated scene)")
