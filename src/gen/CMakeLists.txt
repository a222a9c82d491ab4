# Procedural scenes and ray sets: part of rtaccel_io (src/io/), which the
# scene specs need for their mesh-file case. random.hpp is private to these.
target_sources(rtaccel_io PRIVATE
  scene_generators.cpp
  ray_generators.cpp
  procedural_mesh.cpp
  subdivided_mesh.cpp
)
