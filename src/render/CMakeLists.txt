# rtaccel_render: RGB images, PNG output, text, and the shaded / depth /
# heat-map pictures of `rtaccel render` and `rtaccel bench`.
#
# PNG encoding is stb_image_write (Debian: libstb-dev). Debian's libstb.so
# already holds the implementations of stb_image_write and stb_image, so it is
# linked when it works; otherwise one source file defines them.
include(CheckCXXSourceCompiles)
include(CMakePushCheckState)

find_path(RTACCEL_STB_INCLUDE_DIR stb/stb_image_write.h PATHS /usr/include /usr/local/include)
if(NOT RTACCEL_STB_INCLUDE_DIR)
  message(FATAL_ERROR "rtaccel: stb_image_write.h not found (Debian: apt-get install libstb-dev)")
endif()
find_library(RTACCEL_STB_LIBRARY stb)

set(rtaccel_stb_linked OFF)
if(RTACCEL_STB_LIBRARY)
  cmake_push_check_state(RESET)
  set(CMAKE_REQUIRED_INCLUDES ${RTACCEL_STB_INCLUDE_DIR})
  set(CMAKE_REQUIRED_LIBRARIES ${RTACCEL_STB_LIBRARY})
  set(CMAKE_REQUIRED_QUIET ON)
  check_cxx_source_compiles([=[
    #include <stb/stb_image_write.h>
    #include <stb/stb_image.h>
    int main() {
      unsigned char pixel[3] = {0, 0, 0};
      int w = 0, h = 0, n = 0;
      return stbi_write_png("", 1, 1, 3, pixel, 3) + (stbi_load("", &w, &h, &n, 3) != nullptr);
    }]=] RTACCEL_STB_LIBRARY_WORKS)
  cmake_pop_check_state()
  if(RTACCEL_STB_LIBRARY_WORKS)
    set(rtaccel_stb_linked ON)
  endif()
endif()

add_library(rtaccel_render STATIC image.cpp render.cpp)
target_include_directories(rtaccel_render PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_include_directories(rtaccel_render SYSTEM PUBLIC ${RTACCEL_STB_INCLUDE_DIR})
target_link_libraries(rtaccel_render PUBLIC rtaccel rtaccel_io)
if(rtaccel_stb_linked)
  message(STATUS "rtaccel: PNG output through ${RTACCEL_STB_LIBRARY}")
  target_link_libraries(rtaccel_render PUBLIC ${RTACCEL_STB_LIBRARY})
else()
  message(STATUS "rtaccel: PNG output through stb_image_write compiled in")
  target_sources(rtaccel_render PRIVATE stb_implementation.cpp)
  set_source_files_properties(stb_implementation.cpp PROPERTIES COMPILE_OPTIONS "-w")
endif()
rtaccel_set_warnings(rtaccel_render)
