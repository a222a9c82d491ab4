// fuzz_structure_load: load_structure on arbitrary bytes. The first input
// byte chooses whether the file's checksum is made right before loading
// (bit 0 set): otherwise nearly every mutation would stop at the checksum
// and the tree checks behind it would go unfuzzed. A file that loads must
// trace rays without a fault (the sanitizers watch), in a batch and one by
// one, report hits on the mesh's triangles within each ray's interval and
// occlusion wherever there is a closest hit (whatever the boxes hold, the
// any-hit walk enters every box the closest-hit walk does), and save back
// to the same bytes. (Which hit is closest is not checked: a file's boxes
// need not contain its triangles, and then the answer depends on the order
// the walk takes.)
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <span>
#include <vector>

#include "bvh/wide_serialize.hpp"
#include "rtaccel/saved_structure.hpp"

namespace {

using namespace rtaccel;

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz_structure_load: %s\n", what);
  std::abort();
}

// Rays through the unit cube's neighbourhood from several sides: a
// coherent batch (ordered, traced as streams) and odd ones.
std::vector<Ray> probe_rays() {
  std::vector<Ray> rays;
  for (int i = 0; i < 96; ++i) {
    const float x = float(i % 12) / 6.0f - 0.5f, y = float(i / 12) / 4.0f - 0.5f;
    rays.push_back(Ray{{x, y, -4.0f}, 0.0f, {0.01f, 0.02f, 1.0f}, 1e30f});
  }
  rays.push_back(Ray{{0.5f, 0.5f, 0.5f}, -1.0f, {0.0f, -0.0f, 1.0f}, 10.0f});
  rays.push_back(Ray{{4.0f, 0.25f, 0.25f}, 0.0f, {-1.0f, 0.0f, 0.0f}, 1e30f});
  return rays;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::vector<std::byte> bytes(size - 1);
  if (size > 1) std::memcpy(bytes.data(), data + 1, size - 1);
  if ((data[0] & 1) != 0 && bytes.size() >= 8) {
    const std::uint64_t sum = bvh::structure_checksum(std::span(bytes).first(bytes.size() - 8));
    std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
  }
  BuildOptions options;
  options.threads = 1;
  std::unique_ptr<Accelerator> accel;
  try {
    accel = load_structure(bytes, options);
  } catch (const InvalidStructure&) {
    return 0;
  }
  const std::vector<Ray> rays = probe_rays();
  std::vector<Hit> hits(rays.size());
  std::vector<std::uint8_t> occluded(rays.size());
  accel->intersect(rays, hits);
  accel->occluded(rays, occluded);
  const std::size_t triangles = accel->stats().triangles;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    Hit single;
    accel->intersect(std::span(&rays[i], 1), std::span(&single, 1));
    for (const Hit& hit : {hits[i], single}) {
      if (!hit.is_hit()) continue;
      if (hit.prim >= triangles) fail("a hit on a triangle the mesh does not have");
      if (!(hit.t >= rays[i].tmin && hit.t <= rays[i].tmax)) fail("a hit outside the ray's interval");
      if (occluded[i] == 0) fail("a closest hit but no occlusion");
    }
  }
  (void)accel->stats();
  if (accel->save() != bytes) fail("saving the loaded structure changed its bytes");
  return 0;
}
