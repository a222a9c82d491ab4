// Ray sets: each kind checked against the geometry it claims, with the
// naive structure (an independent answer) finding the primary hits.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/gen/ray_generators.hpp"
#include "rtaccel/gen/scene_generators.hpp"

namespace rtaccel::gen {
namespace {

constexpr RayKind kAllKinds[] = {RayKind::primary, RayKind::diffuse, RayKind::shadow,
                                 RayKind::random};

std::unique_ptr<Accelerator> naive(const TriangleMesh& mesh) {
  BuildOptions options;
  options.accel = "naive";
  return make_accelerator(mesh, options);
}

RayOptions options(unsigned width, unsigned height, std::uint64_t seed = 1) {
  RayOptions o;
  o.width = width;
  o.height = height;
  o.seed = seed;
  return o;
}

bool inside(const Aabb& box, Vec3f p, float tolerance = 0.0f) {
  for (int axis = 0; axis < 3; ++axis) {
    if (p[axis] < box.min[axis] - tolerance || p[axis] > box.max[axis] + tolerance) return false;
  }
  return true;
}

bool same_rays(const std::vector<Ray>& a, const std::vector<Ray>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Ray)) == 0;
}

void expect_no_nan(const std::vector<Ray>& rays) {
  for (std::size_t i = 0; i < rays.size(); ++i) {
    ASSERT_FALSE(is_degenerate_ray(rays[i])) << "ray " << i;
    ASSERT_TRUE(is_finite(rays[i].org)) << "ray " << i;
    ASSERT_TRUE(is_finite(rays[i].dir)) << "ray " << i;
    ASSERT_GT(length(rays[i].dir), 0.5f) << "ray " << i;
  }
}

// Unit geometric normal of a mesh triangle, turned to face against `dir`.
Vec3f facing_normal(const TriangleMesh& mesh, std::uint32_t prim, Vec3f dir) {
  const auto& tri = mesh.indices[prim];
  const Vec3f a = mesh.positions[tri[0]], b = mesh.positions[tri[1]], c = mesh.positions[tri[2]];
  Vec3f n = normalize(cross(b - a, c - a));
  return dot(n, dir) > 0.0f ? -n : n;
}

class RayGenerators : public ::testing::Test {
 protected:
  // Dense enough that a fair share of the primary rays hit something; the
  // naive structure (the independent answer) finds the hits, once per suite.
  static void SetUpTestSuite() {
    mesh_ = new TriangleMesh(uniform_triangles(20000, 9));
    accel_ = naive(*mesh_).release();
    primary_ = new std::vector<Ray>(generate_rays(RayKind::primary, *mesh_, *accel_, options(64, 48)));
    hits_ = new std::vector<Hit>(primary_->size());
    accel_->intersect(*primary_, *hits_);
  }
  static void TearDownTestSuite() {
    delete hits_;
    delete primary_;
    delete accel_;
    delete mesh_;
  }

  const TriangleMesh& mesh = *mesh_;
  const Accelerator& accel = *accel_;
  const std::vector<Ray>& primary = *primary_;
  const std::vector<Hit>& hits = *hits_;
  Aabb box = mesh.bounds();
  float diagonal = length(box.extent());

  std::vector<Ray> rays(RayKind kind, std::uint64_t seed = 1) const {
    return generate_rays(kind, mesh, accel, options(64, 48, seed));
  }

 private:
  static inline TriangleMesh* mesh_ = nullptr;
  static inline Accelerator* accel_ = nullptr;
  static inline std::vector<Ray>* primary_ = nullptr;
  static inline std::vector<Hit>* hits_ = nullptr;
};

TEST(RayKindNames, RoundTrip) {
  for (RayKind kind : kAllKinds) EXPECT_EQ(parse_ray_kind(to_string(kind)), kind);
  EXPECT_THROW(parse_ray_kind("ambient"), std::invalid_argument);
  EXPECT_THROW(parse_ray_kind("Primary"), std::invalid_argument);
}

TEST_F(RayGenerators, PrimaryRaysStartOutsideAndPointAtTheBox) {
  const Vec3f eye = primary[0].org;
  EXPECT_FALSE(inside(box, eye, 0.1f * diagonal));
  for (const Ray& ray : primary) {
    EXPECT_EQ(ray.org, eye);  // a pinhole camera
    EXPECT_NEAR(length(ray.dir), 1.0f, 1e-5f);
    EXPECT_EQ(ray.tmin, 0.0f);
    EXPECT_EQ(ray.tmax, std::numeric_limits<float>::infinity());
    EXPECT_GT(dot(ray.dir, box.center() - ray.org), 0.0f);
  }
  // Odd image sizes have a centre pixel; it looks straight at the box centre.
  const std::vector<Ray> odd = generate_rays(RayKind::primary, mesh, accel, options(33, 21));
  const Vec3f forward = odd[10 * 33 + 16].dir;
  EXPECT_GT(dot(forward, normalize(box.center() - eye)), 0.99999f);
  // The whole box is in view: every corner is closer to the view axis than
  // the top-middle pixel, i.e. inside the cone inscribed in the image.
  // The top row's rays pass through pixel centres, half a pixel (of 21)
  // inside the image's edge.
  auto tan_from_axis = [&](Vec3f d) {
    const float c = dot(forward, normalize(d));
    return std::sqrt(std::max(0.0f, 1.0f - c * c)) / c;
  };
  const float edge_tan = tan_from_axis(odd[16].dir) * 21.0f / 20.0f;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3f q{corner & 1 ? box.max.x : box.min.x, corner & 2 ? box.max.y : box.min.y,
                  corner & 4 ? box.max.z : box.min.z};
    EXPECT_LT(tan_from_axis(q - eye), edge_tan) << "corner " << corner;
  }
  // And the camera sees triangles as well as background.
  std::size_t hit_count = 0;
  for (const Hit& hit : hits) hit_count += hit.is_hit();
  EXPECT_GT(hit_count, hits.size() / 20);
  EXPECT_LT(hit_count, hits.size());
}

TEST_F(RayGenerators, PrimaryRaysIgnoreTheSeed) {
  EXPECT_TRUE(same_rays(rays(RayKind::primary, 1), rays(RayKind::primary, 2)));
}

// The point nearest to all the rays' lines, in the least-squares sense:
// solves sum(I - d d^T) p = sum(I - d d^T) o by Cramer's rule.
Vec3f nearest_point(const std::vector<Ray>& rays) {
  double a[3][3] = {}, b[3] = {};
  for (const Ray& ray : rays) {
    const Vec3f d = normalize(ray.dir);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        const double m = (r == c ? 1.0 : 0.0) - double(d[r]) * double(d[c]);
        a[r][c] += m;
        b[r] += m * double(ray.org[c]);
      }
    }
  }
  auto det = [](const double (&m)[3][3]) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  };
  const double d = det(a);
  Vec3f p;
  for (int axis = 0; axis < 3; ++axis) {
    double m[3][3];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) m[r][c] = c == axis ? b[r] : a[r][c];
    }
    p[axis] = float(det(m) / d);
  }
  return p;
}

TEST_F(RayGenerators, ShadowRaysEndAtTheLight) {
  const std::vector<Ray> shadow = rays(RayKind::shadow);
  // All shadow rays aim at one point light, outside the box.
  const Vec3f light = nearest_point(shadow);
  EXPECT_FALSE(inside(box, light, 0.1f * diagonal));
  for (std::size_t i = 0; i < shadow.size(); ++i) {
    const Ray& ray = shadow[i];
    ASSERT_TRUE(std::isfinite(ray.tmax));
    EXPECT_EQ(ray.tmin, 0.0f);
    const Vec3f end = ray.org + ray.dir * ray.tmax;
    // Just short of the light: within 0.1% of the box diagonal, not past it.
    EXPECT_LT(length(end - light), 1e-3f * diagonal) << i;
    EXPECT_GT(dot(light - end, ray.dir), 0.0f) << i;
    if (hits[i].is_hit()) {
      // Starts at the primary hit, lifted a little toward the viewer.
      const Vec3f p = primary[i].org + primary[i].dir * hits[i].t;
      EXPECT_LT(length(ray.org - p), 1e-3f * diagonal) << i;
      const Vec3f n = facing_normal(mesh, hits[i].prim, primary[i].dir);
      EXPECT_GT(dot(ray.org - p, n), 0.0f) << i;
    } else {
      EXPECT_TRUE(inside(box, ray.org)) << i;
    }
  }
  // The shadow rays from the hits are a mix of lit and occluded ones.
  std::vector<std::uint8_t> occluded(shadow.size());
  accel.occluded(shadow, occluded);
  std::size_t blocked = 0;
  for (std::uint8_t o : occluded) blocked += o;
  EXPECT_GT(blocked, 0u);
  EXPECT_LT(blocked, shadow.size());
}

TEST_F(RayGenerators, ShadowRaysLeaveTheirOwnTriangleOnlyTowardALitSide) {
  const std::vector<Ray> shadow = rays(RayKind::shadow);
  std::vector<Hit> shadow_hits(shadow.size());
  accel.intersect(shadow, shadow_hits);
  const Vec3f light = shadow[0].org + shadow[0].dir * shadow[0].tmax;
  std::size_t lit_side = 0, back_side = 0, unoccluded_back_side = 0;
  for (std::size_t i = 0; i < shadow.size(); ++i) {
    if (!hits[i].is_hit()) continue;
    const Vec3f n = facing_normal(mesh, hits[i].prim, primary[i].dir);
    if (dot(light - shadow[i].org, n) > 0.0f) {
      // The light is on the side the ray was lifted to: the offset keeps the
      // ray from hitting its own triangle.
      ++lit_side;
      EXPECT_FALSE(shadow_hits[i].is_hit() && shadow_hits[i].prim == hits[i].prim) << i;
    } else {
      // The light is behind the surface: the ray crosses the triangle's
      // plane right next to where it started, so it is occluded (unless it
      // started within the offset of an edge and left at a grazing angle).
      ++back_side;
      unoccluded_back_side += !shadow_hits[i].is_hit();
    }
  }
  EXPECT_GT(lit_side, 0u);
  EXPECT_GT(back_side, 0u);
  EXPECT_LE(unoccluded_back_side, back_side / 20);
}

TEST_F(RayGenerators, RandomRaysStartInsideWithUnitDirections) {
  const std::vector<Ray> random = rays(RayKind::random);
  Vec3f mean_dir(0.0f);
  for (const Ray& ray : random) {
    EXPECT_TRUE(inside(box, ray.org));
    EXPECT_NEAR(length(ray.dir), 1.0f, 1e-5f);
    EXPECT_EQ(ray.tmin, 0.0f);
    EXPECT_EQ(ray.tmax, std::numeric_limits<float>::infinity());
    mean_dir += ray.dir;
  }
  // Uniform on the sphere: the mean direction of 3072 rays is within a few
  // standard deviations (1/sqrt(3 * 3072) = 0.01 per axis) of zero.
  mean_dir *= 1.0f / float(random.size());
  EXPECT_LT(length(mean_dir), 0.05f);
}

TEST_F(RayGenerators, DiffuseRaysLeaveTheHitSurfaceIntoItsHemisphere) {
  const std::vector<Ray> diffuse = rays(RayKind::diffuse);
  std::size_t bounced = 0;
  for (std::size_t i = 0; i < diffuse.size(); ++i) {
    const Ray& ray = diffuse[i];
    EXPECT_NEAR(length(ray.dir), 1.0f, 1e-5f);
    EXPECT_EQ(ray.tmin, 0.0f);
    EXPECT_EQ(ray.tmax, std::numeric_limits<float>::infinity());
    if (!hits[i].is_hit()) {
      EXPECT_TRUE(inside(box, ray.org)) << i;
      continue;
    }
    const Vec3f n = facing_normal(mesh, hits[i].prim, primary[i].dir);
    const Vec3f p = primary[i].org + primary[i].dir * hits[i].t;
    EXPECT_GT(dot(ray.dir, n), 0.0f) << i;      // into the hemisphere the ray came from
    EXPECT_GT(dot(ray.org - p, n), 0.0f) << i;  // lifted off on that side
    EXPECT_LT(length(ray.org - p), 1e-3f * diagonal) << i;
    ++bounced;
  }
  EXPECT_GT(bounced, 100u);
}

TEST(RayGeneratorsStatistics, DiffuseDirectionsAreCosineWeighted) {
  // A square facing the camera's side fills much of the image.
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  mesh.indices = {{0, 1, 2}, {0, 2, 3}};
  const auto owned = naive(mesh);
  const std::vector<Ray> primary = generate_rays(RayKind::primary, mesh, *owned, options(96, 96));
  std::vector<Hit> hits(primary.size());
  owned->intersect(primary, hits);
  const std::vector<Ray> diffuse = generate_rays(RayKind::diffuse, mesh, *owned, options(96, 96));
  double cos_sum = 0;
  std::size_t bounced = 0, by_quadrant[4] = {};
  for (std::size_t i = 0; i < hits.size(); ++i) {
    if (!hits[i].is_hit()) continue;
    const Vec3f d = diffuse[i].dir;
    ASSERT_GT(d.z, 0.0f) << i;  // the camera is on the +z side
    cos_sum += d.z;
    ++bounced;
    ++by_quadrant[(d.x >= 0) + 2 * (d.y >= 0)];
  }
  ASSERT_GT(bounced, 2000u);
  // Cosine-weighted: E[cos] = 2/3 (uniform on the hemisphere would be 1/2).
  // The standard deviation of cos is 0.236, so the mean of 2000+ is within
  // 0.02 with a margin of four standard errors.
  EXPECT_NEAR(cos_sum / double(bounced), 2.0 / 3.0, 0.02);
  // No preferred azimuth: each quadrant holds about a quarter.
  for (std::size_t count : by_quadrant) {
    EXPECT_GT(count, bounced / 5);
    EXPECT_LT(count, bounced * 3 / 10);
  }
}

TEST(RayGeneratorsSmall, OneRayPerPixel) {
  const TriangleMesh mesh = uniform_triangles(500, 2);
  const auto owned = naive(mesh);
  const Accelerator& accel = *owned;
  for (RayKind kind : kAllKinds) {
    EXPECT_EQ(generate_rays(kind, mesh, accel, options(64, 48)).size(), 64u * 48u);
    EXPECT_EQ(generate_rays(kind, mesh, accel, options(1, 1)).size(), 1u);
    EXPECT_TRUE(generate_rays(kind, mesh, accel, options(0, 5)).empty());
  }
}

TEST(RayGeneratorsSmall, DeterministicPerSeed) {
  const TriangleMesh mesh = uniform_triangles(2000, 2);
  const auto owned = naive(mesh);
  auto rays = [&](RayKind kind, std::uint64_t seed) {
    return generate_rays(kind, mesh, *owned, options(64, 48, seed));
  };
  for (RayKind kind : {RayKind::diffuse, RayKind::shadow, RayKind::random}) {
    EXPECT_TRUE(same_rays(rays(kind, 3), rays(kind, 3))) << to_string(kind);
  }
  // Shadow rays from hits do not use the seed; the misses' rays do.
  EXPECT_FALSE(same_rays(rays(RayKind::diffuse, 3), rays(RayKind::diffuse, 4)));
  EXPECT_FALSE(same_rays(rays(RayKind::shadow, 3), rays(RayKind::shadow, 4)));
  EXPECT_FALSE(same_rays(rays(RayKind::random, 3), rays(RayKind::random, 4)));
}

// A TraceTarget that is the mesh scaled by 2 about the origin, traced by the
// mesh's own structure (rays scaled by 1/2, which keeps t): every ray set
// must be the mesh's, origins and tmax doubled, directions the same.
// Scaling by a power of two is exact in floats, so the rays must agree
// bit for bit, which holds only if the generator takes its box, its hits
// and its surface points from the target.
TEST(RayGeneratorsTarget, TargetScaledByTwoGivesTheMeshRaysScaledByTwo) {
  const TriangleMesh mesh = uniform_triangles(3000, 4);
  const auto accel = naive(mesh);
  TraceTarget doubled;
  doubled.bounds = {mesh.bounds().min * 2.0f, mesh.bounds().max * 2.0f};
  doubled.intersect = [&](std::span<const Ray> rays, std::span<Hit> hits) {
    std::vector<Ray> halved(rays.begin(), rays.end());
    for (Ray& ray : halved) {
      ray.org = ray.org * 0.5f;
      ray.dir = ray.dir * 0.5f;
    }
    accel->intersect(halved, hits);
  };
  doubled.triangle = [&](const Hit& hit, std::array<Vec3f, 3>& corners) {
    if (!mesh_triangle(mesh, hit, corners)) return false;
    for (Vec3f& corner : corners) corner = corner * 2.0f;
    return true;
  };
  for (RayKind kind : kAllKinds) {
    const std::vector<Ray> expected = generate_rays(kind, mesh, *accel, options(40, 30, 7));
    const std::vector<Ray> actual = generate_rays(kind, doubled, options(40, 30, 7));
    ASSERT_EQ(actual.size(), expected.size());
    for (std::size_t i = 0; i < actual.size(); ++i) {
      ASSERT_EQ(actual[i].org, expected[i].org * 2.0f) << to_string(kind) << " ray " << i;
      ASSERT_EQ(actual[i].dir, expected[i].dir) << to_string(kind) << " ray " << i;
      ASSERT_EQ(actual[i].tmin, expected[i].tmin) << to_string(kind) << " ray " << i;
      ASSERT_EQ(actual[i].tmax, expected[i].tmax * 2.0f) << to_string(kind) << " ray " << i;
    }
  }
}

TEST(RayGeneratorsEdgeCases, EmptyMeshGivesFiniteRaysAroundTheUnitCube) {
  const TriangleMesh empty;
  const auto owned = naive(empty);
  const Accelerator& accel = *owned;
  for (RayKind kind : kAllKinds) {
    const std::vector<Ray> rays = generate_rays(kind, empty, accel, options(16, 16));
    ASSERT_EQ(rays.size(), 256u) << to_string(kind);
    expect_no_nan(rays);
  }
  for (const Ray& ray : generate_rays(RayKind::random, empty, accel, options(8, 8))) {
    EXPECT_TRUE(inside(Aabb{Vec3f(0.0f), Vec3f(1.0f)}, ray.org));
  }
}

TEST(RayGeneratorsEdgeCases, OneTriangleMesh) {
  // A flat box: zero extent along z.
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.indices = {{0, 1, 2}};
  const auto owned = naive(mesh);
  const Accelerator& accel = *owned;
  for (RayKind kind : kAllKinds) {
    const std::vector<Ray> rays = generate_rays(kind, mesh, accel, options(32, 32));
    ASSERT_EQ(rays.size(), 1024u) << to_string(kind);
    expect_no_nan(rays);
  }
  // The camera sees the triangle, and every bounce off it leaves on the
  // camera's side (+z).
  const std::vector<Ray> primary = generate_rays(RayKind::primary, mesh, accel, options(32, 32));
  std::vector<Hit> hits(primary.size());
  accel.intersect(primary, hits);
  const std::vector<Ray> diffuse = generate_rays(RayKind::diffuse, mesh, accel, options(32, 32));
  std::size_t hit_count = 0;
  for (std::size_t i = 0; i < hits.size(); ++i) {
    if (!hits[i].is_hit()) continue;
    ++hit_count;
    EXPECT_GT(diffuse[i].dir.z, 0.0f) << i;
    EXPECT_GT(diffuse[i].org.z, 0.0f) << i;
  }
  EXPECT_GT(hit_count, 50u);
}

TEST(RayGeneratorsEdgeCases, FlaggedTrianglesDoNotPoisonTheBox) {
  // A NaN vertex and a degenerate triangle next to one valid triangle.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {nan, 0, 0}, {2, 2, 2}, {5, 5, 5}};
  mesh.indices = {{0, 1, 2}, {0, 3, 1}, {4, 4, 5}, {0, 1, 99}};
  const auto owned = naive(mesh);
  const Accelerator& accel = *owned;
  for (RayKind kind : kAllKinds) {
    expect_no_nan(generate_rays(kind, mesh, accel, options(16, 16)));
  }
}

}  // namespace
}  // namespace rtaccel::gen
