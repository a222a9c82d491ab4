# rtaccel_bench: the benchmark behind `rtaccel bench` (bench.hpp), as a
# library so the CLI and the tests share it. Embree 3 is measured alongside
# rtaccel's structures when CMake finds it (Debian: libembree-dev).
find_package(nlohmann_json REQUIRED)
find_package(embree 3 QUIET)

add_library(rtaccel_bench STATIC
  # The measurement: run_bench() and what it calls, in that order.
  bench.cpp
  scenes.cpp
  machine.cpp
  progress.cpp
  scene_run.cpp
  ray_sets.cpp
  timing_loop.cpp
  agreement.cpp
  statistics.cpp
  ratios.cpp
  embree_run.cpp
  embree_accelerator.cpp
  pictures.cpp
  json_fields.cpp
  # The goal table: the goal structure against Embree's best query form.
  goal_run.cpp
  builder_run.cpp
  goal_probe.cpp
  goal_cell.cpp
  interleaved_timing.cpp
  # The animation section: motions, the forest, the threshold table, the chart.
  animation.cpp
  motions.cpp
  motion_run.cpp
  motion_tracks.cpp
  threshold_choice.cpp
  forest.cpp
  forest_run.cpp
  line_chart.cpp
  # The tables and report.md, rendered from the JSON.
  terminal_tables.cpp
  report.cpp
  html_report.cpp
  svg_chart.cpp
  animation_tables.cpp
  findings.cpp
  scene_tables.cpp
  goal_tables.cpp
  text_table.cpp
  number_format.cpp
)
target_include_directories(rtaccel_bench PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rtaccel_bench
  PUBLIC rtaccel rtaccel_io rtaccel_render nlohmann_json::nlohmann_json
  PRIVATE TBB::tbb)

if(embree_FOUND AND TARGET embree)
  message(STATUS "rtaccel: bench measures Embree ${embree_VERSION}")
  target_sources(rtaccel_bench PRIVATE embree_tracer.cpp embree_dynamic.cpp)
  # Embree's imported include directories are SYSTEM: its headers stay out of -Werror.
  target_link_libraries(rtaccel_bench PRIVATE embree)
  target_compile_definitions(rtaccel_bench PUBLIC RTACCEL_HAVE_EMBREE=1)
else()
  message(STATUS "rtaccel: Embree 3 not found, the bench runs without it (Debian: libembree-dev)")
  target_sources(rtaccel_bench PRIVATE embree_unavailable.cpp)
endif()

# The build the figures come from, recorded in bench.json. Only machine.cpp
# sees these, so changing the flags recompiles one file.
string(TOUPPER "${CMAKE_BUILD_TYPE}" rtaccel_bench_build_type)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${rtaccel_bench_build_type}}" rtaccel_bench_cxx_flags)
if(CMAKE_BUILD_TYPE)
  set(rtaccel_bench_build_name "${CMAKE_BUILD_TYPE}")
else()
  set(rtaccel_bench_build_name "none")
endif()
set_property(SOURCE machine.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  "RTACCEL_BUILD_TYPE=\"${rtaccel_bench_build_name}\""
  "RTACCEL_CXX_FLAGS=\"${rtaccel_bench_cxx_flags}\"")
rtaccel_set_warnings(rtaccel_bench)
