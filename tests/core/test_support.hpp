// Helpers shared by the core tests.
#pragma once

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rtaccel/accelerator.hpp"

namespace rtaccel::test {

inline std::vector<Hit> trace_closest(const Accelerator& accel, const std::vector<Ray>& rays) {
  std::vector<Hit> hits(rays.size());
  accel.intersect(rays, hits);
  return hits;
}

inline std::vector<std::uint8_t> trace_any(const Accelerator& accel, const std::vector<Ray>& rays) {
  std::vector<std::uint8_t> occluded(rays.size());
  accel.occluded(rays, occluded);
  return occluded;
}

inline std::unique_ptr<Accelerator> build(const TriangleMesh& mesh, const std::string& name, unsigned threads = 1) {
  BuildOptions options;
  options.accel = name;
  options.threads = threads;
  return make_accelerator(mesh, options);
}

inline Ray make_ray(Vec3f org, Vec3f dir, float tmin = 0.0f, float tmax = std::numeric_limits<float>::infinity()) {
  Ray ray;
  ray.org = org;
  ray.dir = dir;
  ray.tmin = tmin;
  ray.tmax = tmax;
  return ray;
}

// Appends the two triangles of the axis-aligned square [x0,x1]x[y0,y1] at height z.
inline void add_square_z(TriangleMesh& mesh, float x0, float y0, float x1, float y1, float z) {
  const auto base = static_cast<std::uint32_t>(mesh.positions.size());
  mesh.positions.insert(mesh.positions.end(), {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}});
  mesh.indices.push_back({base, base + 1, base + 2});
  mesh.indices.push_back({base, base + 2, base + 3});
}

// The 12 triangles of the closed cube [lo, hi]^3, outward-facing.
inline TriangleMesh make_cube(float lo, float hi) {
  TriangleMesh mesh;
  for (int corner = 0; corner < 8; ++corner)
    mesh.positions.push_back({corner & 1 ? hi : lo, corner & 2 ? hi : lo, corner & 4 ? hi : lo});
  const std::uint32_t faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& face : faces) {
    mesh.indices.push_back({face[0], face[1], face[2]});
    mesh.indices.push_back({face[0], face[2], face[3]});
  }
  return mesh;
}

// A gtest parameter name for an accelerator: "bvh-sah" becomes "bvh_sah".
inline std::string accel_param_name(const ::testing::TestParamInfo<std::string>& test_info) {
  std::string name = test_info.param;
  for (char& c : name)
    if (c == '-') c = '_';
  return name;
}

}  // namespace rtaccel::test
