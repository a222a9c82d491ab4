cmake_minimum_required(VERSION 3.20)
project(rtaccel VERSION 0.1.0 LANGUAGES CXX)

# Release unless the caller asks otherwise: the benchmark is the main job.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(RTACCEL_WERROR "Treat warnings in rtaccel's own code as errors" ON)
option(RTACCEL_BUILD_TOOLS "Build the rtaccel command-line tool and its I/O library" ON)
option(RTACCEL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RTACCEL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

include(GNUInstallDirs)
include(cmake/warnings.cmake)
if(RTACCEL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(TBB REQUIRED)

add_subdirectory(src)
if(RTACCEL_BUILD_TOOLS)
  add_subdirectory(tools/rtaccel)
  add_subdirectory(bench)
endif()
if(RTACCEL_BUILD_TESTS AND NOT RTACCEL_BUILD_TOOLS)
  message(STATUS "rtaccel: the tests need the tools (generators, I/O); RTACCEL_BUILD_TOOLS is OFF, so no tests")
elseif(RTACCEL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(cmake/install.cmake)
