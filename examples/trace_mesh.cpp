// Loads a mesh (a file Assimp reads, or a scene spec such as "uniform:10000"),
// builds a BVH over it and traces four rays from outside its bounding box
// toward the centre, printing what each one hits.
#include <cstdio>
#include <exception>
#include <vector>

#include <rtaccel/accelerator.hpp>
#include <rtaccel/gen/scene_generators.hpp>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s MESH_FILE|uniform:N|clustered:N\n", argv[0]);
    return 2;
  }
  try {
    const rtaccel::TriangleMesh mesh = rtaccel::gen::load_mesh(argv[1]);

    rtaccel::BuildOptions options;
    options.accel = "bvh-sah";
    const auto accel = rtaccel::make_accelerator(mesh, options);

    // Four rays from outside the box (+x, -x, +y and -z sides), aimed at its centre.
    const rtaccel::Aabb box = mesh.bounds();
    const rtaccel::Vec3f centre = box.center();
    const rtaccel::Vec3f size = box.extent();
    const rtaccel::Vec3f offsets[] = {{1.0f, 0.1f, 0.2f}, {-1.0f, -0.2f, 0.1f}, {0.2f, 1.0f, -0.1f},
                                      {-0.1f, 0.2f, -1.0f}};
    std::vector<rtaccel::Ray> rays;
    for (const rtaccel::Vec3f& offset : offsets) {
      rtaccel::Ray ray;
      ray.org = centre + offset * size;
      ray.dir = centre - ray.org;  // t = 1 reaches the centre; tmax stays infinite
      rays.push_back(ray);
    }

    std::vector<rtaccel::Hit> hits(rays.size());
    accel->intersect(rays, hits);

    const rtaccel::AccelStats stats = accel->stats();
    std::printf("%s: %zu triangles, %zu nodes, built in %.2f ms\n", stats.accel.c_str(),
                stats.triangles, stats.nodes, stats.build_ms);
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const rtaccel::Ray& r = rays[i];
      const rtaccel::Hit& h = hits[i];
      std::printf("ray %zu from (%g, %g, %g): ", i, r.org.x, r.org.y, r.org.z);
      if (h.is_hit()) {
        const rtaccel::Vec3f p = r.org + r.dir * h.t;
        std::printf("hit triangle %u at t=%g, point (%g, %g, %g), u=%g v=%g\n", h.prim, h.t, p.x, p.y,
                    p.z, h.u, h.v);
      } else {
        std::printf("miss\n");
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
