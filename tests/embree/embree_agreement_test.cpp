// Every rtaccel accelerator against Intel Embree 3 (robust mode, high build
// quality) on the same triangles and the same rays.
//
// Embree's triangle test is watertight (Woop, Benthin, Wald 2013); rtaccel's
// need not be, so a ray through an edge or a vertex may be a hit for one and
// a miss for the other. Such rays are tolerated up to a tiny fraction of each
// ray set and counted in the output; everything else must agree:
//   - hit or miss,
//   - t within kRelativeT on rays both hit,
//   - the same triangle, unless both hits lie at the same t (a tie between
//     triangles sharing the hit point, where either answer is right),
//   - u and v on the same triangle,
//   - occluded or not.
//
// "Relative" is measured against the scale of the numbers the ray-plane solve
// subtracts, not against t alone: L, the distance from the origin to the
// triangle's farthest vertex (t * |dir| <= L). A ray that starts next to a
// triangle (a bounce from a neighbour) has a tiny t made of differences of
// coordinates of size L, and a grazing ray loses another 1/cos(angle): so
//   |t_embree - t_rtaccel| <= max(kRelativeT, 16 eps / cos) * L / |dir|,
//   |u_embree - u_rtaccel| <= max(kBarycentricFloor, 16 eps * L / (h * cos)),
// with h = sqrt(2 * area) the triangle's size (the same for v).
#include <embree3/rtcore.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <ostream>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/gen/ray_generators.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/geometry.hpp"
#include "rtaccel/mesh.hpp"

namespace {

using rtaccel::Hit;
using rtaccel::Ray;
using rtaccel::TriangleMesh;

constexpr double kToleratedFraction = 1e-4;  // of each ray set: grazing and edge rays
constexpr double kRelativeT = 1e-5;
constexpr double kBarycentricFloor = 1e-4;
constexpr double kRoundoff = 16.0 * std::numeric_limits<float>::epsilon();
constexpr unsigned kImageSide = 128;        // generated ray sets have kImageSide^2 rays
constexpr std::size_t kNaiveMaxRays = 1024;  // the naive structure traces a subset
constexpr std::size_t kSceneTriangles = 50000;

// ---- Embree ---------------------------------------------------------------

void fail_on_embree_error(void*, RTCError code, const char* message) {
  ADD_FAILURE() << "Embree error " << int(code) << ": " << (message ? message : "");
}

struct EmbreeDevice {
  RTCDevice device = nullptr;
  EmbreeDevice() {
    device = rtcNewDevice(nullptr);
    if (device) rtcSetDeviceErrorFunction(device, fail_on_embree_error, nullptr);
  }
  ~EmbreeDevice() {
    if (device) rtcReleaseDevice(device);
  }
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;
};

RTCDevice embree_device() {
  static EmbreeDevice instance;
  return instance.device;
}

// One Embree triangle geometry over the mesh's valid triangles; Embree's
// primID indexes `to_mesh`, which gives the triangle's index in the mesh.
class EmbreeScene {
 public:
  explicit EmbreeScene(const TriangleMesh& mesh) {
    const rtaccel::MeshValidation validation = mesh.validate();
    for (std::size_t i = 0; i < mesh.triangle_count(); ++i) {
      if (validation.flags[i] == rtaccel::TriangleFlag::valid) to_mesh_.push_back(std::uint32_t(i));
    }
    RTCDevice device = embree_device();
    scene_ = rtcNewScene(device);
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);

    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(geometry, RTC_BUILD_QUALITY_HIGH);
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.positions.size()));
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
      vertices[3 * i + 0] = mesh.positions[i].x;
      vertices[3 * i + 1] = mesh.positions[i].y;
      vertices[3 * i + 2] = mesh.positions[i].z;
    }
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), to_mesh_.size()));
    for (std::size_t i = 0; i < to_mesh_.size(); ++i) {
      const auto& tri = mesh.indices[to_mesh_[i]];
      indices[3 * i + 0] = tri[0];
      indices[3 * i + 1] = tri[1];
      indices[3 * i + 2] = tri[2];
    }
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene_, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(scene_);
  }
  ~EmbreeScene() { rtcReleaseScene(scene_); }
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  Hit intersect(const Ray& ray) const {
    RTCRayHit rh{};
    rh.ray = to_embree(ray);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcIntersect1(scene_, &context, &rh);
    Hit hit;
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
      hit.t = rh.ray.tfar;
      hit.prim = to_mesh_.at(rh.hit.primID);
      hit.u = rh.hit.u;
      hit.v = rh.hit.v;
    }
    return hit;
  }

  bool occluded(const Ray& ray) const {
    RTCRay r = to_embree(ray);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcOccluded1(scene_, &context, &r);
    return r.tfar == -std::numeric_limits<float>::infinity();
  }

 private:
  static RTCRay to_embree(const Ray& ray) {
    RTCRay r{};
    r.org_x = ray.org.x;
    r.org_y = ray.org.y;
    r.org_z = ray.org.z;
    r.tnear = ray.tmin;
    r.dir_x = ray.dir.x;
    r.dir_y = ray.dir.y;
    r.dir_z = ray.dir.z;
    r.time = 0.0f;
    r.tfar = ray.tmax;
    r.mask = ~0u;
    r.id = 0;
    r.flags = 0;
    return r;
  }

  RTCScene scene_ = nullptr;
  std::vector<std::uint32_t> to_mesh_;
};

// ---- Scenes, ray sets and Embree's answers, built once per scene ---------

struct RaySet {
  std::string name;
  std::vector<Ray> rays;
  std::vector<Hit> embree_hits;
  std::vector<std::uint8_t> embree_occluded;
};

struct SceneData {
  TriangleMesh mesh;
  std::vector<RaySet> ray_sets;
};

// Rays of our own, independent of the generators: origins in a box twice the
// scene's size, unnormalized directions, finite and infinite segments.
std::vector<Ray> random_segments(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed) {
  const rtaccel::Aabb box = mesh.bounds();
  const rtaccel::Vec3f centre = box.center();
  const rtaccel::Vec3f size = box.extent();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::uniform_real_distribution<float> scale(0.1f, 4.0f);
  std::vector<Ray> rays(count);
  for (Ray& ray : rays) {
    ray.org = centre + rtaccel::Vec3f(unit(rng), unit(rng), unit(rng)) * size;
    rtaccel::Vec3f dir;
    do {
      dir = {unit(rng), unit(rng), unit(rng)};
    } while (rtaccel::dot(dir, dir) < 1e-4f || rtaccel::dot(dir, dir) > 1.0f);
    const float s = scale(rng);
    ray.dir = dir * (s * rtaccel::length(size));
    ray.tmin = (rng() % 4 == 0) ? 0.0f : 0.3f * (unit(rng) + 1.0f) / s;
    ray.tmax = (rng() % 3 == 0) ? std::numeric_limits<float>::infinity()
                                : ray.tmin + 1.5f * (unit(rng) + 1.0f) / s;
  }
  return rays;
}

TriangleMesh make_scene(const std::string& name) {
  if (name == "uniform") return rtaccel::gen::uniform_triangles(kSceneTriangles, 11);
  if (name == "clustered") return rtaccel::gen::clustered_triangles(kSceneTriangles, 12);
  throw std::invalid_argument("unknown scene " + name);
}

const SceneData& scene_data(const std::string& name) {
  static std::map<std::string, std::unique_ptr<SceneData>> cache;
  auto& slot = cache[name];
  if (slot) return *slot;

  auto data = std::make_unique<SceneData>();
  data->mesh = make_scene(name);
  const EmbreeScene embree(data->mesh);

  // The generators need some accelerator to find primary hits.
  rtaccel::BuildOptions options;
  options.accel = "bvh-sah";
  const auto finder = rtaccel::make_accelerator(data->mesh, options);
  rtaccel::gen::RayOptions ray_options;
  ray_options.width = kImageSide;
  ray_options.height = kImageSide;
  ray_options.seed = 5;
  for (auto kind : {rtaccel::gen::RayKind::primary, rtaccel::gen::RayKind::diffuse,
                    rtaccel::gen::RayKind::shadow, rtaccel::gen::RayKind::random}) {
    data->ray_sets.push_back(
        {rtaccel::gen::to_string(kind), rtaccel::gen::generate_rays(kind, data->mesh, *finder, ray_options), {}, {}});
  }
  data->ray_sets.push_back({"segments", random_segments(data->mesh, kImageSide * kImageSide, 17), {}, {}});

  for (RaySet& set : data->ray_sets) {
    set.embree_hits.resize(set.rays.size());
    set.embree_occluded.resize(set.rays.size());
    for (std::size_t i = 0; i < set.rays.size(); ++i) {
      set.embree_hits[i] = embree.intersect(set.rays[i]);
      set.embree_occluded[i] = embree.occluded(set.rays[i]) ? 1 : 0;
    }
  }
  slot = std::move(data);
  return *slot;
}

// ---- Comparison -----------------------------------------------------------

struct Agreement {
  std::size_t rays = 0;
  std::size_t both_hit = 0;
  std::size_t hit_vs_miss = 0;  // one hits, the other misses
  std::size_t t_differs = 0;    // both hit, t beyond kRelativeT
  std::size_t prim_ties = 0;    // both hit at the same t, on different triangles
  std::size_t uv_differs = 0;   // same triangle, barycentrics apart
  std::size_t occluded_differs = 0;
  double worst_t_ratio = 0;   // largest |t difference| / its tolerance
  double worst_uv_ratio = 0;  // the same for u and v

  std::size_t hit_disagreements() const { return hit_vs_miss + t_differs + uv_differs; }
};

// The rounding scales of a hit on `prim` by `ray` (see the top of the file).
struct Conditioning {
  double t_tolerance = 0;
  double uv_tolerance = 0;
};

Conditioning conditioning(const TriangleMesh& mesh, std::uint32_t prim, const Ray& ray) {
  const auto& tri = mesh.indices[prim];
  const rtaccel::Vec3f p0 = mesh.positions[tri[0]];
  const rtaccel::Vec3f p1 = mesh.positions[tri[1]];
  const rtaccel::Vec3f p2 = mesh.positions[tri[2]];
  const double far = std::max({double(rtaccel::length(p0 - ray.org)), double(rtaccel::length(p1 - ray.org)),
                               double(rtaccel::length(p2 - ray.org))});
  const rtaccel::Vec3f n = rtaccel::cross(p1 - p0, p2 - p0);
  const double n_len = rtaccel::length(n);
  const double dir_len = rtaccel::length(ray.dir);
  const double cosine = std::max(std::abs(double(rtaccel::dot(n, ray.dir))) / (n_len * dir_len), 1e-12);
  const double size = std::sqrt(n_len);
  Conditioning c;
  c.t_tolerance = std::max(kRelativeT, kRoundoff / cosine) * far / dir_len;
  c.uv_tolerance = std::max(kBarycentricFloor, kRoundoff * far / (size * cosine));
  return c;
}

Agreement compare(const TriangleMesh& mesh, const RaySet& set, std::span<const std::size_t> picked,
                  std::span<const Hit> hits, std::span<const std::uint8_t> occluded) {
  Agreement a;
  a.rays = picked.size();
  for (std::size_t k = 0; k < picked.size(); ++k) {
    const Ray& ray = set.rays[picked[k]];
    const Hit& e = set.embree_hits[picked[k]];
    const Hit& r = hits[k];
    if (set.embree_occluded[picked[k]] != (occluded[k] != 0)) ++a.occluded_differs;
    if (e.is_hit() != r.is_hit()) {
      ++a.hit_vs_miss;
      continue;
    }
    if (!e.is_hit()) continue;
    ++a.both_hit;
    const Conditioning c = conditioning(mesh, e.prim, ray);
    const double diff = std::abs(double(e.t) - double(r.t));
    a.worst_t_ratio = std::max(a.worst_t_ratio, diff / c.t_tolerance);
    if (diff > c.t_tolerance) {
      ++a.t_differs;
    } else if (e.prim != r.prim) {
      ++a.prim_ties;
    } else {
      const double uv_diff = std::max(std::abs(double(e.u) - double(r.u)), std::abs(double(e.v) - double(r.v)));
      a.worst_uv_ratio = std::max(a.worst_uv_ratio, uv_diff / c.uv_tolerance);
      if (uv_diff > c.uv_tolerance) ++a.uv_differs;
    }
  }
  return a;
}

// ---- The tests ------------------------------------------------------------

struct Case {
  std::string scene;
  std::string accel;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.scene << "/" << c.accel; }

class EmbreeAgreement : public ::testing::TestWithParam<Case> {};

TEST_P(EmbreeAgreement, HitsAndOcclusionMatchEmbree) {
  const Case& c = GetParam();
  ASSERT_NE(embree_device(), nullptr) << "rtcNewDevice failed";
  const SceneData& data = scene_data(c.scene);

  rtaccel::BuildOptions options;
  options.accel = c.accel;
  const auto accel = rtaccel::make_accelerator(data.mesh, options);
  ASSERT_NE(accel, nullptr);

  for (const RaySet& set : data.ray_sets) {
    SCOPED_TRACE("scene " + c.scene + ", accel " + c.accel + ", rays " + set.name);
    // The naive structure costs rays x triangles: it traces an even subset.
    const std::size_t stride =
        c.accel == "naive" ? std::max<std::size_t>(1, set.rays.size() / kNaiveMaxRays) : 1;
    std::vector<std::size_t> picked;
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < set.rays.size(); i += stride) {
      picked.push_back(i);
      rays.push_back(set.rays[i]);
    }
    std::vector<Hit> hits(rays.size());
    std::vector<std::uint8_t> occluded(rays.size(), 2);
    accel->intersect(rays, hits);
    accel->occluded(rays, occluded);

    for (std::size_t k = 0; k < hits.size(); ++k) {
      if (hits[k].is_hit()) {
        ASSERT_LT(hits[k].prim, data.mesh.triangle_count()) << "ray " << picked[k];
      }
      ASSERT_LE(occluded[k], 1) << "ray " << picked[k] << ": occluded flag not written";
    }

    const Agreement a = compare(data.mesh, set, picked, hits, occluded);
    std::printf(
        "[ embree   ] %-9s %-12s %-9s rays %6zu  both hit %6zu  hit/miss %zu  t %zu  uv %zu  ties %zu  "
        "occluded %zu  worst t/tol %.3f uv/tol %.3f\n",
        c.scene.c_str(), c.accel.c_str(), set.name.c_str(), a.rays, a.both_hit, a.hit_vs_miss, a.t_differs,
        a.uv_differs, a.prim_ties, a.occluded_differs, a.worst_t_ratio, a.worst_uv_ratio);

    const double tolerated = kToleratedFraction * double(a.rays);
    EXPECT_LT(double(a.hit_disagreements()), tolerated)
        << a.hit_vs_miss << " hit/miss, " << a.t_differs << " t and " << a.uv_differs
        << " barycentric disagreements in " << a.rays << " rays";
    EXPECT_LT(double(a.occluded_differs), tolerated)
        << a.occluded_differs << " occlusion disagreements in " << a.rays << " rays";
    // A ray set that hits nothing would test nothing: the camera must see the scene.
    if (set.name == "primary") {
      EXPECT_GT(a.both_hit * 100, a.rays) << "fewer than 1% of the primary rays hit";
    }
  }
}

std::vector<Case> all_cases() {
  std::vector<Case> cases;
  for (const char* scene : {"uniform", "clustered"}) {
    for (const std::string& accel : rtaccel::accelerator_names()) cases.push_back({scene, accel});
  }
  return cases;
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  std::string name = info.param.scene + "_" + info.param.accel;
  for (char& ch : name) {
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(AllAccelerators, EmbreeAgreement, ::testing::ValuesIn(all_cases()), case_name);

}  // namespace
