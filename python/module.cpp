// The Python module `rtaccel._core` (re-exported by the package rtaccel):
// meshes from numpy arrays or files, every accelerator of the library with
// its options, scenes of many meshes and instances (scene_binding.cpp),
// closest-hit, any-hit, all-hits and closest-point queries over numpy arrays
// (the GIL released while they run), refit and statistics. Errors are Python
// exceptions carrying the library's message:
// ValueError for bad input and options, RuntimeError for files that cannot
// be read.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "mesh_handle.hpp"
#include "library_types.hpp"
#include "scene_binding.hpp"
#include "rtaccel/accelerator.hpp"
#include "rtaccel/all_hits.hpp"
#include "rtaccel/closest_point.hpp"
#include "rtaccel/gen/scene_generators.hpp"

namespace rtaccel::python {

TriangleTest triangle_test_named(const std::string& name) {
  if (name == "watertight") return TriangleTest::watertight;
  if (name == "moller-trumbore") return TriangleTest::moller_trumbore;
  throw InvalidOptions("triangle_test must be watertight or moller-trumbore, got '" + name + "'");
}

py::dict stats_dict(const AccelStats& s) {
  py::dict out;
  out["accel"] = s.accel;
  out["triangles"] = s.triangles;
  out["valid_triangles"] = s.valid_triangles;
  out["nodes"] = s.nodes;
  out["leaves"] = s.leaves;
  out["max_depth"] = s.max_depth;
  out["node_bytes"] = s.node_bytes;
  out["index_bytes"] = s.index_bytes;
  out["triangle_bytes"] = s.triangle_bytes;
  out["mesh_copy_bytes"] = s.mesh_copy_bytes;
  out["total_bytes"] = s.total_bytes();
  out["bytes_per_triangle"] = s.bytes_per_triangle();
  out["mean_leaf_triangles"] = s.mean_leaf_triangles;
  out["max_leaf_triangles"] = s.max_leaf_triangles;
  out["sah_cost"] = s.sah_cost;
  out["sah_cost_at_build"] = s.sah_cost_at_build;
  out["refits"] = s.refits;
  out["build_ms"] = s.build_ms;
  out["triangle_test"] = s.triangle_test;
  out["simd"] = s.simd;
  return out;
}

namespace {

py::array_t<float> vertices_of(const Mesh& self) {
  auto out = new_array<float>(self.mesh->positions.size(), 3);
  float* to = out.mutable_data();
  for (const Vec3f& p : self.mesh->positions) {
    to[0] = p.x, to[1] = p.y, to[2] = p.z;
    to += 3;
  }
  return out;
}

py::array_t<std::uint32_t> triangles_of(const Mesh& self) {
  auto out = new_array<std::uint32_t>(self.mesh->indices.size(), 3);
  std::uint32_t* to = out.mutable_data();
  for (const auto& triangle : self.mesh->indices) to = std::copy(triangle.begin(), triangle.end(), to);
  return out;
}

py::dict validation_of(const Mesh& self) {
  const MeshValidation v = self.mesh->validate();
  py::dict out;
  out["triangles"] = v.triangles;
  out["valid"] = v.valid;
  out["index_out_of_range"] = v.index_out_of_range;
  out["non_finite"] = v.non_finite;
  out["degenerate"] = v.degenerate;
  return out;
}

class Accelerator {
 public:
  Accelerator(const Mesh& mesh, const std::string& accel, unsigned threads, const std::string& triangle_test,
              const std::string& wide_builder, const std::string& wide_isa) {
    options_.accel = accel;
    options_.threads = threads;
    options_.triangle_test = triangle_test_named(triangle_test);
    options_.wide_builder = wide_builder;
    options_.wide_isa = wide_isa;
    py::gil_scoped_release unlocked;
    // The compact layout shares the module's mesh instead of copying it.
    accel_ = accel == "bvh8-compact" ? make_compact_accelerator(mesh.mesh, options_)
                                     : make_accelerator(*mesh.mesh, options_);
  }

  py::dict intersect(const py::array& rays) const {
    std::vector<Ray>& storage = scratch_rays();
    const std::span<const Ray> traced = rays_from_array(rays, storage);
    std::vector<Hit>& hits = scratch_hits();
    hits.resize(traced.size());
    {
      py::gil_scoped_release unlocked;
      const std::shared_lock reading(refitting_);
      accel_->intersect(traced, hits);
    }
    py::dict out;
    put_array<float>(out, "t", hits, 0, [](const Hit& hit, std::size_t) { return hit.t; });
    put_prim_and_uv(out, hits);
    return out;
  }

  py::array_t<bool> occluded(const py::array& rays) const {
    std::vector<Ray>& storage = scratch_rays();
    const std::span<const Ray> traced = rays_from_array(rays, storage);
    std::vector<std::uint8_t>& blocked = scratch_flags();
    blocked.resize(traced.size());
    {
      py::gil_scoped_release unlocked;
      const std::shared_lock reading(refitting_);
      accel_->occluded(traced, blocked);
    }
    return bool_array(blocked);
  }

  bool refit(const Mesh& mesh) {
    py::gil_scoped_release unlocked;
    const std::unique_lock writing(refitting_);
    return accel_->refit(*mesh.mesh);
  }
  bool can_refit() const { return accel_->can_refit(); }

  py::dict stats() const {
    // With the GIL held: a refit holds the lock only while it holds no GIL.
    const std::shared_lock reading(refitting_);
    return stats_dict(accel_->stats());
  }

 private:
  BuildOptions options_;
  std::unique_ptr<rtaccel::Accelerator> accel_;
  // Queries run without the GIL and may come from several Python threads;
  // a refit must not run beside them (nor beside another refit).
  mutable std::shared_mutex refitting_;
};

class ClosestPoints {
 public:
  ClosestPoints(const Mesh& mesh, unsigned threads) {
    py::gil_scoped_release unlocked;
    query_ = std::make_unique<ClosestPointQuery>(*mesh.mesh, threads);
  }

  py::dict query(const py::array& points) const {
    // Kept from one call to the next, as scratch_rays is.
    thread_local std::vector<Vec3f> storage;
    thread_local std::vector<ClosestPoint> found;
    const std::span<const Vec3f> queries = points_from_array(points, storage);
    found.resize(queries.size());
    {
      py::gil_scoped_release unlocked;
      query_->closest(queries, found);
    }
    py::dict out;
    put_array<float>(out, "points", found, 3, [](const ClosestPoint& p, std::size_t c) { return p.point[int(c)]; });
    put_array<float>(out, "distance", found, 0, [](const ClosestPoint& p, std::size_t) { return p.distance; });
    put_prim_and_uv(out, found);
    return out;
  }

 private:
  std::unique_ptr<ClosestPointQuery> query_;
};

class AllHits {
 public:
  AllHits(const Mesh& mesh, unsigned threads) {
    py::gil_scoped_release unlocked;
    query_ = std::make_unique<AllHitsQuery>(*mesh.mesh, threads);
  }

  py::array_t<std::uint32_t> count(const py::array& rays) const {
    std::vector<Ray>& storage = scratch_rays();
    const std::span<const Ray> traced = rays_from_array(rays, storage);
    auto out = new_array<std::uint32_t>(traced.size());
    {
      py::gil_scoped_release unlocked;
      query_->count(traced, std::span<std::uint32_t>(out.mutable_data(), traced.size()));
    }
    return out;
  }

  py::dict hits(const py::array& rays) const {
    std::vector<Ray>& storage = scratch_rays();
    const std::span<const Ray> traced = rays_from_array(rays, storage);
    std::vector<std::size_t> first;
    std::vector<SurfaceHit> found;
    {
      py::gil_scoped_release unlocked;
      query_->hits(traced, first, found);
    }
    py::dict out;
    auto ray = new_array<std::uint32_t>(found.size());
    std::uint32_t* ray_out = ray.mutable_data();
    for (std::size_t r = 0; r + 1 < first.size(); ++r)
      std::fill(ray_out + first[r], ray_out + first[r + 1], std::uint32_t(r));
    out["ray"] = ray;
    put_array<float>(out, "t", found, 0, [](const SurfaceHit& hit, std::size_t) { return hit.t; });
    put_prim_and_uv(out, found);
    return out;
  }

 private:
  std::unique_ptr<AllHitsQuery> query_;
};

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "Ray queries against triangle meshes: every acceleration structure of the rtaccel library "
            "(bvh8 by default), watertight, with numpy arrays in and out.";
  m.attr("MISS") = py::int_(kInvalidPrim);
  m.def("accelerator_names", &accelerator_names, "The structures Accelerator can build, by name.");

  py::class_<Mesh>(m, "Mesh", "A triangle mesh: vertices (N, 3) and triangles (M, 3) of vertex indices.")
      .def(py::init([](const py::array& vertices, const py::array& triangles) {
             return Mesh{std::make_shared<const TriangleMesh>(mesh_from_arrays(vertices, triangles))};
           }),
           py::arg("vertices"), py::arg("triangles"))
      .def_static(
          "load",
          [](const std::string& path) {
            py::gil_scoped_release unlocked;
            return Mesh{std::make_shared<const TriangleMesh>(gen::load_mesh(path))};
          },
          py::arg("path"),
          "A mesh file (OBJ, PLY, OFF, STL, glTF and what Assimp reads) or a scene spec such as "
          "'uniform:1000' or 'sphere:3'.")
      .def_property_readonly("vertices", &vertices_of, "A copy of the vertices, float32 (N, 3).")
      .def_property_readonly("triangles", &triangles_of, "A copy of the triangles, uint32 (M, 3).")
      .def_property_readonly("triangle_count", [](const Mesh& self) { return self.mesh->triangle_count(); })
      .def("validate", &validation_of,
           "How many triangles can be hit, and why the others cannot (out-of-range index, NaN or infinite "
           "corner, zero area).");

  py::class_<Accelerator>(m, "Accelerator", "An acceleration structure built over a mesh.")
      .def(py::init<const Mesh&, const std::string&, unsigned, const std::string&, const std::string&,
                    const std::string&>(),
           py::arg("mesh"), py::arg("accel") = "bvh8", py::arg("threads") = 0u,
           py::arg("triangle_test") = "watertight", py::arg("wide_builder") = "sah", py::arg("wide_isa") = "auto")
      .def("intersect", &Accelerator::intersect, py::arg("rays"),
           "Closest hits of rays (N, 6) or (N, 8): a dict of t (float32, inf on a miss), prim (uint32, "
           "rtaccel.MISS on a miss) and uv (float32 (N, 2), the barycentric weights of the second and third "
           "corner).")
      .def("occluded", &Accelerator::occluded, py::arg("rays"),
           "Whether each ray hits anything within [tmin, tmax] (bool (N,)).")
      .def("refit", &Accelerator::refit, py::arg("mesh"),
           "Follows the mesh's moved vertices, keeping the tree; False where a rebuild is needed.")
      .def_property_readonly("can_refit", &Accelerator::can_refit)
      .def("stats", &Accelerator::stats, "Node counts, depth, bytes, SAH cost and build time.");

  py::class_<AllHits>(m, "AllHits", "Every crossing of rays with a mesh, each once (exact at shared edges).")
      .def(py::init<const Mesh&, unsigned>(), py::arg("mesh"), py::arg("threads") = 0u)
      .def("count", &AllHits::count, py::arg("rays"), "Crossings of each ray (N, 6) or (N, 8) (uint32 (N,)).")
      .def("hits", &AllHits::hits, py::arg("rays"),
           "Every crossing, ray by ray and by t within each: a dict of ray (uint32, the ray's index), t, prim "
           "and uv.");

  py::class_<ClosestPoints>(m, "ClosestPoints", "Nearest surface points of a mesh (a BVH walked best first).")
      .def(py::init<const Mesh&, unsigned>(), py::arg("mesh"), py::arg("threads") = 0u)
      .def("query", &ClosestPoints::query, py::arg("points"),
           "For points (N, 3): a dict of points (float32 (N, 3), on the surface), distance (float32), prim "
           "(uint32, the triangle; rtaccel.MISS for a non-finite point or a mesh without valid triangles) and uv "
           "(float32 (N, 2), the weights of the triangle's second and third corner).");

  bind_scene(m);
}

}  // namespace rtaccel::python
