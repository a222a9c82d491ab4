# The rtaccel command line. Its libraries (rtaccel_io, rtaccel_render,
# rtaccel_bench) are built from src/ and bench/.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

add_executable(rtaccel_cli
  main.cpp
  commands/common.cpp
  commands/scene.cpp
  commands/rays.cpp
  commands/trace.cpp
  commands/build.cpp
  commands/info.cpp
  commands/accels.cpp
  commands/bench.cpp
  commands/render.cpp
)
set_target_properties(rtaccel_cli PROPERTIES OUTPUT_NAME rtaccel)
target_link_libraries(rtaccel_cli PRIVATE rtaccel_io rtaccel_bench rtaccel_render CLI11::CLI11 nlohmann_json::nlohmann_json)
rtaccel_set_warnings(rtaccel_cli)
