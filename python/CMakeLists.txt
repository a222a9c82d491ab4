# The Python module `rtaccel` (pybind11, numpy arrays in and out), built for
# one interpreter: RTACCEL_PYTHON_EXECUTABLE, by default Debian's own
# /usr/bin/python3, the one Debian's python3-numpy, python3-pybind11 and
# python3-pytest install for (the first python3 on PATH may be another).
# Skipped with a message where that interpreter, pybind11 or numpy is
# missing; never built under the sanitizers (a sanitized module cannot load
# into an interpreter that is not).
if(EXISTS /usr/bin/python3)
  set(default_python /usr/bin/python3)
else()
  set(default_python python3)
endif()
set(RTACCEL_PYTHON_EXECUTABLE ${default_python} CACHE FILEPATH "Interpreter the Python module is built for")

execute_process(
  COMMAND ${RTACCEL_PYTHON_EXECUTABLE} -c "import numpy, pybind11; print(pybind11.get_cmake_dir())"
  OUTPUT_VARIABLE pybind11_dir OUTPUT_STRIP_TRAILING_WHITESPACE
  RESULT_VARIABLE probe ERROR_QUIET)
if(NOT probe EQUAL 0)
  message(STATUS "rtaccel: no Python module (${RTACCEL_PYTHON_EXECUTABLE} lacks numpy or pybind11: "
                 "apt-get install python3-numpy python3-pybind11 pybind11-dev python3-dev)")
  return()
endif()

set(Python_EXECUTABLE ${RTACCEL_PYTHON_EXECUTABLE})
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET HINTS ${pybind11_dir})
if(NOT pybind11_FOUND)
  message(STATUS "rtaccel: no Python module (pybind11's CMake package not found)")
  return()
endif()

pybind11_add_module(rtaccel_python MODULE
  module.cpp
  arrays.cpp
  scene_binding.cpp
)
# The package build/python/rtaccel: the compiled _core and the pure-Python
# parts (the Open3D-compatible RaycastingScene), copied at every build.
set_target_properties(rtaccel_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/rtaccel)
set(package_sources rtaccel/__init__.py rtaccel/open3d_compat.py rtaccel/trimesh_compat.py)
set(copied)
foreach(source ${package_sources})
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/python/${source}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${source} ${CMAKE_BINARY_DIR}/python/${source}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${source})
  list(APPEND copied ${CMAKE_BINARY_DIR}/python/${source})
endforeach()
add_custom_target(rtaccel_python_package ALL DEPENDS ${copied})
add_dependencies(rtaccel_python rtaccel_python_package)
target_link_libraries(rtaccel_python PRIVATE rtaccel rtaccel_io)
rtaccel_set_warnings(rtaccel_python)
set(RTACCEL_PYTHON_MODULE_DIR ${CMAKE_BINARY_DIR}/python PARENT_SCOPE)
set(RTACCEL_PYTHON_BUILT ON PARENT_SCOPE)
message(STATUS "rtaccel: Python module for ${Python_EXECUTABLE} in ${CMAKE_BINARY_DIR}/python")
