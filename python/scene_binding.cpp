// rtaccel.Scene over rtaccel::Scene: meshes, instances of other scenes with
// 3x4 or 4x4 transforms, masks, enable and disable, new vertex positions
// refitted or rebuilt at commit, and closest-hit and any-hit queries naming
// the geometry and instance of each hit.
//
// The library lets any number of threads query committed scenes but nothing
// change a scene meanwhile, nor one that it instances. Python threads may do
// both at once (queries run without the GIL), so every Scene call takes one
// module-wide lock: shared for queries, exclusive for changes and commits.
// It is taken after the GIL is released, never while holding it.
#include "scene_binding.hpp"

#include <pybind11/numpy.h>

#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "library_types.hpp"
#include "mesh_handle.hpp"
#include "rtaccel/scene.hpp"

namespace rtaccel::python {

namespace {

std::shared_mutex& scenes_lock() {
  static std::shared_mutex lock;
  return lock;
}

// A (3, 4) or (4, 4) affine transform (the last row of a 4x4 must be 0 0 0 1).
Transform3x4 transform_from_array(const py::array& matrix) {
  const bool shape_ok =
      matrix.ndim() == 2 && (matrix.shape(0) == 3 || matrix.shape(0) == 4) && matrix.shape(1) == 4;
  if (!shape_ok) throw std::invalid_argument("transform must have shape (3, 4) or (4, 4)");
  if (matrix.dtype().kind() != 'f' && matrix.dtype().kind() != 'i' && matrix.dtype().kind() != 'u')
    throw std::invalid_argument("transform must be a real array, got dtype " + std::string(py::str(matrix.dtype())));
  const auto values = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(matrix);
  const double* m = values.data();
  if (matrix.shape(0) == 4 && !(m[12] == 0 && m[13] == 0 && m[14] == 0 && m[15] == 1))
    throw std::invalid_argument("a (4, 4) transform's last row must be 0 0 0 1 (an affine map)");
  Transform3x4 transform;
  for (int i = 0; i < 12; ++i) transform.m[std::size_t(i)] = static_cast<float>(m[i]);
  return transform;
}

std::uint32_t mask_value(long long mask) {
  if (mask < 0 || mask > (long long)std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument("mask must be in [0, 2^32), got " + std::to_string(mask));
  return static_cast<std::uint32_t>(mask);
}

// One mask per ray, or none (None: every bit set).
std::vector<std::uint32_t> masks_from(const py::object& masks, std::size_t rays) {
  if (masks.is_none()) return {};
  const py::array array = py::array::ensure(masks);
  if (!array || array.ndim() != 1 || std::size_t(array.shape(0)) != rays)
    throw std::invalid_argument("masks must be None or an array of shape (" + std::to_string(rays) + ",)");
  if (array.dtype().kind() != 'i' && array.dtype().kind() != 'u')
    throw std::invalid_argument("masks must be an integer array, got dtype " + std::string(py::str(array.dtype())));
  const auto values = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(array);
  std::vector<std::uint32_t> out(rays);
  for (std::size_t i = 0; i < rays; ++i) out[i] = mask_value(values.data()[i]);
  return out;
}

RebuildPolicy::Mode rebuild_mode_named(const std::string& name) {
  if (name == "refit_or_rebuild") return RebuildPolicy::Mode::refit_or_rebuild;
  if (name == "always_refit") return RebuildPolicy::Mode::always_refit;
  if (name == "always_rebuild") return RebuildPolicy::Mode::always_rebuild;
  throw InvalidOptions("rebuild must be refit_or_rebuild, always_refit or always_rebuild, got '" + name + "'");
}

// Runs a change or a commit: without the GIL, alone.
template <class Body>
auto changing(Body&& body) {
  py::gil_scoped_release unlocked;
  const std::unique_lock exclusive(scenes_lock());
  return body();
}
// Runs a query: without the GIL, beside other queries only.
template <class Body>
auto querying(Body&& body) {
  py::gil_scoped_release unlocked;
  const std::shared_lock shared(scenes_lock());
  return body();
}

class PyScene {
 public:
  PyScene(const std::string& accel, unsigned threads, const std::string& triangle_test, const std::string& rebuild,
          double max_sah_growth) {
    SceneOptions options;
    options.build.accel = accel;
    options.build.threads = threads;
    options.build.triangle_test = triangle_test_named(triangle_test);
    options.rebuild.mode = rebuild_mode_named(rebuild);
    if (!(max_sah_growth >= 1.0))
      throw InvalidOptions("max_sah_growth must be at least 1, got " + std::to_string(max_sah_growth));
    options.rebuild.max_sah_growth = max_sah_growth;
    scene_ = std::make_shared<rtaccel::Scene>(options);
  }

  GeometryId add_mesh(const Mesh& mesh) {
    return changing([&] { return scene_->add_mesh(*mesh.mesh); });
  }
  GeometryId add_instance(const PyScene& instanced, const py::array& transform, long long mask, std::uint32_t id) {
    const Transform3x4 object_to_world = transform_from_array(transform);
    const std::uint32_t instance_mask = mask_value(mask);
    return changing([&] { return scene_->add_instance(instanced.scene_, object_to_world, instance_mask, id); });
  }
  void update_vertices(GeometryId mesh, const py::array& vertices) {
    const std::vector<Vec3f> positions = points_from_array(vertices);
    changing([&] { scene_->update_vertices(mesh, positions); });
  }
  void set_transform(GeometryId instance, const py::array& transform) {
    const Transform3x4 object_to_world = transform_from_array(transform);
    changing([&] { scene_->set_transform(instance, object_to_world); });
  }
  void set_mask(GeometryId geometry, long long mask) {
    const std::uint32_t value = mask_value(mask);
    changing([&] { scene_->set_mask(geometry, value); });
  }
  void enable(GeometryId geometry) { changing([&] { scene_->enable(geometry); }); }
  void disable(GeometryId geometry) { changing([&] { scene_->disable(geometry); }); }
  void remove(GeometryId geometry) { changing([&] { scene_->remove(geometry); }); }
  void commit() { changing([&] { scene_->commit(); }); }
  bool committed() const {
    return querying([&] { return scene_->committed(); });
  }

  py::dict intersect(const py::array& rays, const py::object& masks) const {
    std::vector<Ray>& storage = scratch_rays();
    const std::span<const Ray> traced = rays_from_array(rays, storage);
    const std::vector<std::uint32_t> ray_masks = masks_from(masks, traced.size());
    std::vector<Hit>& hits = scratch_hits();
    hits.resize(traced.size());
    querying([&] { scene_->intersect(traced, hits, ray_masks); });
    py::dict out;
    put_array<float>(out, "t", hits, 0, [](const Hit& hit, std::size_t) { return hit.t; });
    put_prim_and_uv(out, hits);
    put_array<std::uint32_t>(out, "geom", hits, 0, [](const Hit& hit, std::size_t) { return hit.geom; });
    put_array<std::uint32_t>(out, "inst", hits, 0, [](const Hit& hit, std::size_t) { return hit.inst; });
    return out;
  }

  py::array_t<bool> occluded(const py::array& rays, const py::object& masks) const {
    std::vector<Ray>& storage = scratch_rays();
    const std::span<const Ray> traced = rays_from_array(rays, storage);
    const std::vector<std::uint32_t> ray_masks = masks_from(masks, traced.size());
    std::vector<std::uint8_t>& blocked = scratch_flags();
    blocked.resize(traced.size());
    querying([&] { scene_->occluded(traced, blocked, ray_masks); });
    return bool_array(blocked);
  }

  py::dict stats() const {
    const SceneStats s = querying([&] { return scene_->stats(); });
    py::dict out;
    out["meshes"] = s.meshes;
    out["user_geometries"] = s.user_geometries;
    out["instances"] = s.instances;
    out["triangles"] = s.triangles;
    out["instanced_triangles"] = s.instanced_triangles;
    out["top_level_nodes"] = s.top_level_nodes;
    out["bytes"] = s.bytes;
    out["commit_ms"] = s.commit_ms;
    out["top_level_ms"] = s.top_level_ms;
    out["refits"] = s.refits;
    out["rebuilds"] = s.rebuilds;
    out["builds"] = s.builds;
    return out;
  }
  py::dict mesh_stats(GeometryId mesh) const {
    return stats_dict(querying([&] { return scene_->mesh_stats(mesh); }));
  }
  py::array_t<float> bounds() const {
    const Aabb box = querying([&] { return scene_->bounds(); });
    auto out = new_array<float>(2, 3);
    float* to = out.mutable_data();
    for (int axis = 0; axis < 3; ++axis) to[axis] = box.min[axis], to[3 + axis] = box.max[axis];
    return out;
  }

 private:
  std::shared_ptr<rtaccel::Scene> scene_;
};

}  // namespace

void bind_scene(py::module_& m) {
  py::class_<PyScene>(m, "Scene",
                      "Many meshes and instances of other scenes under one two-level structure (rtaccel/scene.hpp). "
                      "Changes take effect at commit(); queries see the last commit.")
      .def(py::init<const std::string&, unsigned, const std::string&, const std::string&, double>(),
           py::arg("accel") = "bvh8", py::arg("threads") = 0u, py::arg("triangle_test") = "watertight",
           py::arg("rebuild") = "refit_or_rebuild", py::arg("max_sah_growth") = 1.1,
           "accel: every mesh's structure; rebuild: what commit does with moved vertices (refit_or_rebuild "
           "refits and rebuilds where the SAH cost grew past max_sah_growth times its cost at build).")
      .def("add_mesh", &PyScene::add_mesh, py::arg("mesh"), "Adds a copy of the mesh; returns its geometry id.")
      .def("add_instance", &PyScene::add_instance, py::arg("scene"), py::arg("transform"),
           py::arg("mask") = 0xFFFFFFFFll, py::arg("id") = 0u,
           "Places a committed scene (without instances of its own) with an object-to-world transform, (3, 4) or "
           "(4, 4); hits through it report `id` as inst. Returns its geometry id.")
      .def("update_vertices", &PyScene::update_vertices, py::arg("geometry"), py::arg("vertices"),
           "New positions (N, 3) for a mesh, the same count; refitted or rebuilt at commit.")
      .def("set_transform", &PyScene::set_transform, py::arg("geometry"), py::arg("transform"))
      .def("set_mask", &PyScene::set_mask, py::arg("geometry"), py::arg("mask"),
           "Rays whose mask shares no bit with it pass through the geometry or instance.")
      .def("enable", &PyScene::enable, py::arg("geometry"))
      .def("disable", &PyScene::disable, py::arg("geometry"))
      .def("remove", &PyScene::remove, py::arg("geometry"))
      .def("commit", &PyScene::commit,
           "Builds what changed. Commit a scene after the scenes it instances have committed.")
      .def_property_readonly("committed", &PyScene::committed)
      .def("intersect", &PyScene::intersect, py::arg("rays"), py::arg("masks") = py::none(),
           "Closest hits of rays (N, 6) or (N, 8), masks None or (N,) integers: a dict of t, prim, uv, geom (the "
           "mesh's id in the scene that holds it) and inst (the instance's id, rtaccel.MISS for the scene's own "
           "meshes); prim and geom are rtaccel.MISS on a miss.")
      .def("occluded", &PyScene::occluded, py::arg("rays"), py::arg("masks") = py::none(),
           "Whether each ray hits anything within [tmin, tmax] (bool (N,)).")
      .def("stats", &PyScene::stats, "What the last commit built and did.")
      .def("mesh_stats", &PyScene::mesh_stats, py::arg("geometry"),
           "The structure of one mesh as last committed (sah_cost against sah_cost_at_build shows what refits did).")
      .def_property_readonly("bounds", &PyScene::bounds, "The committed scene's world box, float32 (2, 3): min, max.");
}

}  // namespace rtaccel::python
