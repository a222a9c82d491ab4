// Stand-in for embree_tracer.cpp and embree_dynamic.cpp when CMake did not
// find Embree 3.
#include <stdexcept>

#include "bench/embree_dynamic.hpp"
#include "bench/embree_tracer.hpp"

namespace rtaccel::bench {

bool embree_available() { return false; }

std::string embree_version() { return {}; }

std::shared_ptr<const EmbreeScene> make_embree_scene(const TriangleMesh&, const EmbreeOptions&) {
  throw std::logic_error("rtaccel was built without Embree 3");
}

std::unique_ptr<EmbreeMovingMesh> make_embree_moving_mesh(const TriangleMesh&, const EmbreeOptions&, EmbreeUpdate) {
  throw std::logic_error("rtaccel was built without Embree 3");
}

std::unique_ptr<EmbreeInstances> make_embree_instances(std::span<const TriangleMesh>, std::span<const EmbreePlacement>,
                                                       const TriangleMesh&, const EmbreeOptions&) {
  throw std::logic_error("rtaccel was built without Embree 3");
}

}  // namespace rtaccel::bench
