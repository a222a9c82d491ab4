find_package(assimp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

# Mesh and ray-file I/O plus procedural scenes and ray sets; installed as
# rtaccel::io so embedding programs can load meshes the way the CLI does.
add_library(rtaccel_io
  io/mesh_import.cpp
  io/ply_guard.cpp
  io/off_guard.cpp
  io/gltf_guard.cpp
  io/obj_writer.cpp
  io/text_scan.cpp
  io/file_access.cpp
  io/ray_files.cpp
  gen/scene_generators.cpp
  gen/ray_generators.cpp
  gen/procedural_mesh.cpp
  gen/subdivided_mesh.cpp
)
add_library(rtaccel::io ALIAS rtaccel_io)
set_target_properties(rtaccel_io PROPERTIES EXPORT_NAME io)
target_include_directories(rtaccel_io PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/tools>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(rtaccel_io PUBLIC rtaccel PRIVATE assimp::assimp nlohmann_json::nlohmann_json)
rtaccel_set_warnings(rtaccel_io)

add_subdirectory(render)

add_executable(rtaccel_cli
  main.cpp
  commands/common.cpp
  commands/scene.cpp
  commands/rays.cpp
  commands/trace.cpp
  commands/info.cpp
  commands/accels.cpp
  commands/bench.cpp
  commands/render.cpp
)
set_target_properties(rtaccel_cli PROPERTIES OUTPUT_NAME rtaccel)
target_link_libraries(rtaccel_cli PRIVATE rtaccel_io rtaccel_bench rtaccel_render CLI11::CLI11 nlohmann_json::nlohmann_json)
rtaccel_set_warnings(rtaccel_cli)
