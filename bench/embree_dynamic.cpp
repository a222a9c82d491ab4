// Embree's moving mesh and instanced scene (see embree_dynamic.hpp). Only
// compiled when CMake finds Embree 3.
#include "bench/embree_dynamic.hpp"

#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/embree_common.hpp"

namespace rtaccel::bench {
namespace {


class MovingMesh final : public EmbreeMovingMesh {
 public:
  MovingMesh(const TriangleMesh& mesh, const EmbreeOptions& options, EmbreeUpdate update)
      : tracer_(options), vertex_count_(mesh.positions.size()) {
    const RTCBuildQuality quality = embree::parse_quality(options.quality);
    const bool refit = update == EmbreeUpdate::refit;
    RTCScene scene = tracer_.scene.get();
    rtcSetSceneFlags(scene, refit ? RTC_SCENE_FLAG_DYNAMIC : RTC_SCENE_FLAG_NONE);
    rtcSetSceneBuildQuality(scene, refit ? RTC_BUILD_QUALITY_LOW : quality);
    embree::TriangleGeometry made =
        embree::new_triangle_geometry(tracer_.device, mesh, refit ? RTC_BUILD_QUALITY_REFIT : quality);
    geometry_ = made.geometry;
    vertices_ = made.vertices;
    to_mesh_ = std::move(made.to_mesh);
    if (geometry_ != nullptr) {
      rtcAttachGeometry(scene, geometry_);
      rtcReleaseGeometry(geometry_);  // the scene holds it
    }
    tracer_.commit();
    stats_.accel = refit ? "embree refit" : "embree rebuild";
    stats_.triangles = mesh.triangle_count();
    stats_.valid_triangles = to_mesh_.size();
  }

  void move_vertices(std::span<const Vec3f> positions) override {
    if (positions.size() != vertex_count_) {
      throw std::invalid_argument("embree moving mesh: " + std::to_string(vertex_count_) + " vertices, the update " +
                                  std::to_string(positions.size()));
    }
    if (geometry_ == nullptr) return;
    std::memcpy(vertices_, positions.data(), positions.size_bytes());
    rtcUpdateGeometryBuffer(geometry_, RTC_BUFFER_TYPE_VERTEX, 0);
    rtcCommitGeometry(geometry_);
    tracer_.commit();
  }

  void intersect(std::span<const Ray> rays, std::span<Hit> hits) const override {
    tracer_.intersect(rays, hits, [&](const RTCRayHit& query) {
      Hit hit{query.ray.tfar, to_mesh_[query.hit.primID], query.hit.u, query.hit.v};
      hit.geom = 0;
      return hit;
    });
  }
  void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override {
    tracer_.occluded(rays, occluded);
  }
  AccelStats stats() const override { return stats_; }
  void intersect_counting(std::span<const Ray>, std::span<Hit>, std::span<RayCost>) const override {
    throw std::logic_error("embree: per-ray traversal counts are not available");
  }
  std::size_t device_bytes() const override { return tracer_.device.bytes(); }

 private:
  embree::SceneTracer tracer_;
  std::size_t vertex_count_ = 0;
  RTCGeometry geometry_ = nullptr;  // owned by the scene
  float* vertices_ = nullptr;       // Embree's vertex buffer
  std::vector<std::uint32_t> to_mesh_;
  AccelStats stats_;
};

class Instances final : public EmbreeInstances {
 public:
  Instances(std::span<const TriangleMesh> meshes, std::span<const EmbreePlacement> placements,
            const TriangleMesh& ground, const EmbreeOptions& options)
      : tracer_(options) {
    const RTCBuildQuality quality = embree::parse_quality(options.quality);
    RTCDevice device = tracer_.device.get();
    for (const TriangleMesh& mesh : meshes) {
      auto scene = std::make_unique<embree::Scene>(tracer_.device);
      rtcSetSceneBuildQuality(scene->get(), quality);
      embree::TriangleGeometry made = embree::new_triangle_geometry(tracer_.device, mesh, quality);
      if (made.geometry == nullptr) throw std::invalid_argument("embree instances: a mesh has no valid triangle");
      rtcAttachGeometry(scene->get(), made.geometry);
      rtcReleaseGeometry(made.geometry);
      embree::commit_scene(scene->get(), tracer_.threads);
      tracer_.device.check("rtcCommitScene (instanced mesh)");
      to_mesh_.push_back(std::move(made.to_mesh));
      mesh_scenes_.push_back(std::move(scene));
    }
    RTCScene top = tracer_.scene.get();
    rtcSetSceneBuildQuality(top, quality);
    // The ground is geometry 0 and placement i geometry i + 1 (0 stays free
    // without a ground).
    embree::TriangleGeometry floor = embree::new_triangle_geometry(tracer_.device, ground, quality);
    ground_to_mesh_ = std::move(floor.to_mesh);
    if (floor.geometry != nullptr) {
      rtcAttachGeometryByID(top, floor.geometry, 0);
      rtcReleaseGeometry(floor.geometry);
      tracer_.device.check("the ground");
    }
    instance_mesh_.reserve(placements.size());
    instances_.reserve(placements.size());
    for (std::size_t i = 0; i < placements.size(); ++i) {
      const EmbreePlacement& placement = placements[i];
      if (placement.mesh >= meshes.size()) throw std::invalid_argument("embree instances: no such mesh");
      RTCGeometry instance = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(instance, mesh_scenes_[placement.mesh]->get());
      rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, placement.object_to_world.m.data());
      rtcCommitGeometry(instance);
      rtcAttachGeometryByID(top, instance, unsigned(i + 1));
      rtcReleaseGeometry(instance);  // the top level holds it
      instances_.push_back(instance);
      instance_mesh_.push_back(placement.mesh);
    }
    tracer_.device.check("the instances");
    tracer_.commit();
    stats_.accel = "embree instances";
  }

  void set_transforms(std::span<const Transform3x4> object_to_world) override {
    if (object_to_world.size() != instances_.size()) {
      throw std::invalid_argument("embree instances: " + std::to_string(instances_.size()) + " instances, " +
                                  std::to_string(object_to_world.size()) + " transforms");
    }
    for (std::size_t i = 0; i < instances_.size(); ++i) {
      rtcSetGeometryTransform(instances_[i], 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, object_to_world[i].m.data());
      rtcCommitGeometry(instances_[i]);
    }
    tracer_.commit();
  }

  void intersect(std::span<const Ray> rays, std::span<Hit> hits) const override {
    tracer_.intersect(rays, hits, [&](const RTCRayHit& query) {
      Hit hit;
      hit.t = query.ray.tfar;
      hit.u = query.hit.u;
      hit.v = query.hit.v;
      hit.geom = 0;
      const unsigned instance = query.hit.instID[0];
      if (instance == RTC_INVALID_GEOMETRY_ID) {
        hit.prim = ground_to_mesh_[query.hit.primID];
      } else {
        hit.inst = instance - 1;
        hit.prim = to_mesh_[instance_mesh_[instance - 1]][query.hit.primID];
      }
      return hit;
    });
  }
  void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override {
    tracer_.occluded(rays, occluded);
  }
  AccelStats stats() const override { return stats_; }
  void intersect_counting(std::span<const Ray>, std::span<Hit>, std::span<RayCost>) const override {
    throw std::logic_error("embree: per-ray traversal counts are not available");
  }
  std::size_t device_bytes() const override { return tracer_.device.bytes(); }

 private:
  embree::SceneTracer tracer_;
  std::vector<std::unique_ptr<embree::Scene>> mesh_scenes_;  // after tracer_: released before its device
  std::vector<std::vector<std::uint32_t>> to_mesh_;          // per mesh: Embree primID -> triangle
  std::vector<std::uint32_t> ground_to_mesh_;
  std::vector<RTCGeometry> instances_;  // owned by the top level
  std::vector<std::uint32_t> instance_mesh_;
  AccelStats stats_;
};

}  // namespace

std::unique_ptr<EmbreeMovingMesh> make_embree_moving_mesh(const TriangleMesh& mesh, const EmbreeOptions& options,
                                                          EmbreeUpdate update) {
  return std::make_unique<MovingMesh>(mesh, options, update);
}

std::unique_ptr<EmbreeInstances> make_embree_instances(std::span<const TriangleMesh> meshes,
                                                       std::span<const EmbreePlacement> placements,
                                                       const TriangleMesh& ground, const EmbreeOptions& options) {
  return std::make_unique<Instances>(meshes, placements, ground, options);
}

}  // namespace rtaccel::bench
