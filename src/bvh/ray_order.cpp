#include "ray_order.hpp"

#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

namespace rtaccel::bvh {

namespace {

constexpr std::uint32_t kCells = 1u << kRayOrderBitsPerAxis;
constexpr int kKeyBits = 3 * kRayOrderBitsPerAxis + 3;
constexpr int kDigitBits = (kKeyBits + 1) / 2;  // two counting passes
constexpr std::uint32_t kBuckets = 1u << kDigitBits;
static_assert(2 * kDigitBits >= kKeyBits && kKeyBits <= 32);

// Rays a block of the parallel sort takes at least: fewer do not repay a task.
constexpr std::size_t kMinRaysPerBlock = 16384;

// The bounds come from every kBoundsStride-th ray: they only scale the
// cells (a ray outside them is clamped to the edge cell), and reading every
// ray's origin once more cost as much as the sort.
constexpr std::size_t kBoundsStride = 16;

// Spreads the low kRayOrderBitsPerAxis bits of v to every third bit.
constexpr std::uint32_t spread_bits(std::uint32_t v) {
  std::uint32_t spread = 0;
  for (int bit = 0; bit < kRayOrderBitsPerAxis; ++bit) spread |= ((v >> bit) & 1u) << (3 * bit);
  return spread;
}

constexpr std::array<std::uint32_t, kCells> kSpread = [] {
  std::array<std::uint32_t, kCells> table{};
  for (std::uint32_t v = 0; v < kCells; ++v) table[v] = spread_bits(v);
  return table;
}();

// Maps a coordinate to its cell in [0, kCells) along one axis; NaN to cell 0.
struct AxisCells {
  float low = 0.0f, scale = 0.0f;
  AxisCells(float lo, float hi) {
    const float extent = hi - lo;
    if (extent > 0.0f && std::isfinite(extent)) low = lo, scale = float(kCells) / extent;
  }
  std::uint32_t cell(float v) const {
    float position = (v - low) * scale;
    if (!(position >= 0.0f)) position = 0.0f;  // NaN too
    return std::uint32_t(std::min(position, float(kCells - 1)));
  }
};

struct PointBounds {
  Vec3f lo{std::numeric_limits<float>::infinity()}, hi{-std::numeric_limits<float>::infinity()};
  void add(const Vec3f& p) {
    // Only finite points: one infinite origin must not flatten every cell.
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) return;
    lo = Vec3f(std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z));
    hi = Vec3f(std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z));
  }
  void add(const PointBounds& other) {
    lo = Vec3f(std::min(lo.x, other.lo.x), std::min(lo.y, other.lo.y), std::min(lo.z, other.lo.z));
    hi = Vec3f(std::max(hi.x, other.hi.x), std::max(hi.y, other.hi.y), std::max(hi.z, other.hi.z));
  }
  bool single_point() const { return !(lo.x < hi.x || lo.y < hi.y || lo.z < hi.z); }
};

// Runs work(block, begin, end) over `blocks` equal parts of [0, count).
template <class Work>
void for_each_block(std::size_t blocks, std::size_t count, Work&& work) {
  const auto run = [&](std::size_t block) { work(block, block * count / blocks, (block + 1) * count / blocks); };
  if (blocks == 1) {
    run(0);
    return;
  }
  tbb::parallel_for(std::size_t{0}, blocks, std::size_t{1}, run, tbb::simple_partitioner());
}

PointBounds sampled_bounds(std::span<const Ray> rays, Vec3f Ray::*member) {
  PointBounds bounds;
  for (std::size_t i = 0; i < rays.size(); i += kBoundsStride) bounds.add(rays[i].*member);
  bounds.add(rays.back().*member);
  return bounds;
}

}  // namespace

bool ordering_pays(std::span<const Ray> rays) {
  return !rays.empty() && !sampled_bounds(rays, &Ray::org).single_point();
}

void order_rays_for_traversal(std::span<const Ray> rays, std::uint32_t* order, bool parallel,
                              RayOrderScratch& scratch) {
  const std::size_t count = rays.size();
  if (count == 0) return;
  const std::size_t blocks =
      parallel ? std::clamp<std::size_t>(count / kMinRaysPerBlock, 1, std::size_t(tbb::this_task_arena::max_concurrency()))
               : 1;
  PointBounds bounds = sampled_bounds(rays, &Ray::org);
  const bool by_direction = bounds.single_point();
  if (by_direction) bounds = sampled_bounds(rays, &Ray::dir);
  const AxisCells cells_x(bounds.lo.x, bounds.hi.x), cells_y(bounds.lo.y, bounds.hi.y),
      cells_z(bounds.lo.z, bounds.hi.z);

  std::vector<std::uint32_t>& keys = scratch.keys;
  std::vector<std::uint32_t>& first_pass = scratch.first_pass;
  keys.resize(count);
  first_pass.resize(count);
  for_each_block(blocks, count, [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3f& p = by_direction ? rays[i].dir : rays[i].org;
      const std::uint32_t curve =
          kSpread[cells_x.cell(p.x)] | kSpread[cells_y.cell(p.y)] << 1 | kSpread[cells_z.cell(p.z)] << 2;
      keys[i] = std::uint32_t(direction_octant(rays[i].dir)) << (3 * kRayOrderBitsPerAxis) | curve;
    }
  });

  // Two stable counting passes, low digit first, over ray indices; each
  // block's share of a bucket follows the earlier blocks' share.
  std::vector<std::vector<std::uint32_t>> counts(blocks, std::vector<std::uint32_t>(kBuckets));
  const auto counting_pass = [&](const std::uint32_t* from, std::uint32_t* to, int shift) {
    const auto digit = [&](std::size_t i) { return (keys[from ? from[i] : i] >> shift) & (kBuckets - 1); };
    for_each_block(blocks, count, [&](std::size_t block, std::size_t begin, std::size_t end) {
      std::vector<std::uint32_t>& histogram = counts[block];
      std::fill(histogram.begin(), histogram.end(), 0u);
      for (std::size_t i = begin; i < end; ++i) ++histogram[digit(i)];
    });
    std::uint32_t next = 0;
    for (std::uint32_t bucket = 0; bucket < kBuckets; ++bucket) {
      for (std::size_t block = 0; block < blocks; ++block) {
        const std::uint32_t in_block = counts[block][bucket];
        counts[block][bucket] = next;
        next += in_block;
      }
    }
    for_each_block(blocks, count, [&](std::size_t block, std::size_t begin, std::size_t end) {
      std::uint32_t* place = counts[block].data();
      for (std::size_t i = begin; i < end; ++i) to[place[digit(i)]++] = from ? from[i] : std::uint32_t(i);
    });
  };
  counting_pass(nullptr, first_pass.data(), 0);
  counting_pass(first_pass.data(), order, kDigitBits);
}

}  // namespace rtaccel::bvh
