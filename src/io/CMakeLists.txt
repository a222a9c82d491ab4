find_package(assimp REQUIRED)
find_package(nlohmann_json REQUIRED)

# Mesh and ray-file I/O plus procedural scenes and ray sets (the generator
# sources join from src/gen/); installed as rtaccel::io so embedding programs
# can load meshes the way the CLI does. Public headers: include/rtaccel/io/
# and include/rtaccel/gen/. detail/ is private to the library.
add_library(rtaccel_io
  mesh_import.cpp
  ply_guard.cpp
  off_guard.cpp
  gltf_guard.cpp
  obj_writer.cpp
  text_scan.cpp
  file_access.cpp
  ray_files.cpp
  structure_file.cpp
  scene_file.cpp
  scene_import.cpp
)
add_library(rtaccel::io ALIAS rtaccel_io)
set_target_properties(rtaccel_io PROPERTIES EXPORT_NAME io)
target_include_directories(rtaccel_io PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(rtaccel_io PUBLIC rtaccel PRIVATE assimp::assimp nlohmann_json::nlohmann_json)
rtaccel_set_warnings(rtaccel_io)
