// Ray streams over the wide BVH (closest hit): up to kStreamRays coherent
// rays of one octant walk the tree together, each node fetched once for all
// of them and tested against each ray with the single-ray 8-wide box test,
// children pushed with the mask of the rays that entered them (the ray-stream
// traversal of Tsakok 2009 and Fuetterling et al. 2015, as Embree's
// coherent streams do it). Each leaf is tested by every ray of its mask with
// the ray's own LeafTester, so every ray gets the answer it gets alone: the
// box test only prunes, the same test lane for lane, and the closest hit
// does not depend on the order leaves are visited in. Included by
// wide_kernel.hpp inside its instruction-set namespace.
#pragma once
// (no includes: see wide_kernel.hpp)

// Rays per stream at most: 64 measured 6% slower on the meshes' camera rays
// (longer masks to scatter, fewer rays sharing the deeper nodes), 16 the
// same as 32 or up to 4% slower.
inline constexpr int kStreamRays = 32;
using StreamMask = std::uint32_t;

// One ray of a stream: its traced ray, box operands, leaf test and best hit.
template <int Width, class Test>
struct StreamRay {
  using F = typename Lanes<Width>::F;
  TraceableRay traced;
  BoxRay<Width> box_ray;
  LeafTester<Test> leaf_tester;
  F cull_tmin;
  float tmax, cull_tmax;
  Hit hit;
  explicit StreamRay(const Ray& input)
      : traced(input),
        box_ray(traced.ray),
        leaf_tester(traced.ray),
        cull_tmin(splat<F>(widen_lower(traced.ray.tmin))),
        tmax(traced.ray.tmax),
        cull_tmax(widen_upper(tmax)) {}
  StreamRay(const StreamRay&) = delete;  // leaf_tester refers to traced
};

// Storage for a stream's rays, made in place.
template <int Width, class Test>
class StreamRays {
 public:
  StreamRay<Width, Test>& operator[](int r) {
    return *std::launder(reinterpret_cast<StreamRay<Width, Test>*>(storage_[r]));
  }
  void make(int r, const Ray& ray) { new (storage_[r]) StreamRay<Width, Test>(ray); }

 private:
  static_assert(std::is_trivially_destructible_v<StreamRay<Width, Test>>);
  alignas(StreamRay<Width, Test>) unsigned char storage_[kStreamRays][sizeof(StreamRay<Width, Test>)];
};

struct StreamEntry {
  std::uint32_t ref;
  StreamMask rays;
};

// The children of `node` any ray of `rays` enters, with the mask of those
// rays, nearest last: ordered by the entries of the stream's first ray
// that enters them, the others after them.
template <int Width, int kOctant, class Test>
[[gnu::always_inline]] inline int stream_children(const WideNode<Width>& node, StreamMask rays,
                                                  StreamRays<Width, Test>& stream, StreamEntry* children) {
  using F = typename Lanes<Width>::F;
  StreamMask child_rays[Width] = {};
  float order_key[Width];
  for (float& key : order_key) key = std::numeric_limits<float>::infinity();
  bool ordered = false;
  for (StreamMask bits = rays; bits != 0; bits &= bits - 1) {
    const int r = __builtin_ctz(bits);
    StreamRay<Width, Test>& ray = stream[r];
    F entry;
    unsigned entered = intersect_children<Width, true, kOctant>(node, ray.box_ray, ray.cull_tmin,
                                                                 splat<F>(ray.cull_tmax), entry);
    if (entered != 0 && !ordered) {
      for (int slot = 0; slot < Width; ++slot)
        order_key[slot] = (entered >> slot) & 1u ? entry[slot] : std::numeric_limits<float>::infinity();
      ordered = true;
    }
    for (; entered != 0; entered &= entered - 1) child_rays[__builtin_ctz(entered)] |= StreamMask(1) << r;
  }
  // The entered children by key, descending (insertion sort, count <= Width).
  float keys[Width];
  int count = 0;
  for (int slot = 0; slot < Width; ++slot) {
    if (child_rays[slot] == 0) continue;
    const StreamEntry child{node.child[slot], child_rays[slot]};
    const float key = order_key[slot];
    int position = count++;
    while (position > 0 && keys[position - 1] < key) {
      children[position] = children[position - 1];
      keys[position] = keys[position - 1];
      --position;
    }
    children[position] = child;
    keys[position] = key;
  }
  return count;
}

// Closest hit of rays[index[r]] for r < count (count <= kStreamRays) into
// hits[index[r]]; returns the rays tested per node fetched: how much the
// stream shared.
template <int Width, WideLeaves kLeaves, class Test, int kOctant>
float stream_closest(const WideBvh<Width>& bvh, const Ray* rays, const std::uint32_t* index, int count, Hit* hits) {
  StreamRays<Width, Test> stream;
  StreamMask live = 0;
  for (int r = 0; r < count; ++r) {
    stream.make(r, rays[index[r]]);
    if (!is_degenerate_ray(stream[r].traced.ray)) live |= StreamMask(1) << r;
  }
  StreamEntry stack[kWideStackLevels * (Width - 1) + 1];
  int stack_size = 0;
  if (live != 0) stack[stack_size++] = {0, live};
  std::size_t fetches = 0, tests = 0;
  TrianglePack gathered[ChildRef::kMaxPacksPerLeaf];  // index packs: a leaf's triangles, read once per stream
  while (stack_size > 0) {
    StreamEntry current = stack[--stack_size];
    for (;;) {
      if (!ChildRef::is_leaf(current.ref)) {
        ++fetches;
        tests += std::size_t(__builtin_popcount(current.rays));
        const WideNode<Width>& node = bvh.node(current.ref);
        StreamEntry children[Width];
        const int entered = stream_children<Width, kOctant>(node, current.rays, stream, children);
        if (entered == 0) break;
        for (int c = 0; c < entered; ++c) {
          const std::uint32_t ref = children[c].ref;
          __builtin_prefetch(ChildRef::is_leaf(ref) ? leaf_address<Width, kLeaves>(bvh, ChildRef::first_pack(ref))
                                                    : reinterpret_cast<const char*>(bvh.blocks.data() + ref));
        }
        for (int c = 0; c < entered - 1; ++c) stack[stack_size++] = children[c];
        current = children[entered - 1];
        continue;
      }
      const std::uint32_t first_pack = ChildRef::first_pack(current.ref), packs = ChildRef::pack_count(current.ref);
      const TrianglePack* leaf = leaf_packs<Width, kLeaves>(bvh, first_pack, packs, gathered);
      for (StreamMask bits = current.rays; bits != 0; bits &= bits - 1) {
        StreamRay<Width, Test>& ray = stream[__builtin_ctz(bits)];
        bool found = false;
        for (std::uint32_t p = 0; p < packs; ++p)
          found |= ray.leaf_tester.closest(leaf[p], ray.traced.ray.tmin, ray.tmax, ray.hit, AcceptEveryHit{},
                                           ray.traced.t_scale);
        if (found) ray.cull_tmax = widen_upper(ray.tmax);
      }
      break;
    }
  }
  for (int r = 0; r < count; ++r) {
    Hit hit = stream[r].hit;
    hit.t = stream[r].traced.to_caller_t(hit.t);
    hits[index[r]] = hit;
  }
  return fetches == 0 ? 0.0f : float(tests) / float(fetches);
}

// Streams need this many rays of one octant in a row, tmin >= 0 (the
// octant-specialized box test; NaN fails)...
inline constexpr int kStreamMinRays = 8;
// ...whose directions lie within this angle of the first one's (cosine):
// neighbouring camera rays and rays towards one light do, bounce rays do
// not, and their masks would thin out at once.
inline constexpr float kStreamCoherentCosine = 0.995f;

inline bool streams(const Ray& ray) { return ray.tmin >= 0.0f; }

// A stream whose nodes were shared by fewer rays than this on average did
// not pay: on the 1M-triangle soups' camera rays streams traced 7-13%
// slower than one ray at a time, on the meshes' 6-8% faster. With this
// bar (a sweep of 0, 6 and 10) the soups trace as one ray at a time and
// the meshes keep the gain.
inline constexpr float kStreamMinRaysPerNode = 6.0f;

template <class RayAt>
bool coherent_directions(int count, RayAt&& ray_at) {
  const Vec3f first = ray_at(0).dir;
  const float first_squared = dot(first, first);
  constexpr float kCosineSquared = kStreamCoherentCosine * kStreamCoherentCosine;
  for (int i = 1; i < count; ++i) {
    const Vec3f dir = ray_at(i).dir;
    const float cosine_scaled = dot(first, dir);  // >= 0: one octant
    if (!(cosine_scaled * cosine_scaled >= kCosineSquared * first_squared * dot(dir, dir))) return false;
  }
  return true;
}

// Traces rays[index(i)] for i < count: runs of coherent rays as streams
// (trace_stream(octant, first, n)), the others in spans one ray at a time
// (trace_singles(first, n): a loop of its own, compiled apart from the
// stream walk, so the single-ray walk keeps its registers).
//
// Looking for runs reads every ray once more before it is traced, which on
// bounce rays (scattered in memory, and never coherent) cost 4%: after
// kStreamAttempts runs in a row fail the coherence test, or streams in a
// row share too little (kStreamMinRaysPerNode), the rest of the range is
// traced one at a time.
inline constexpr int kStreamAttempts = 2;

template <class Index, class TraceSingles, class TraceStream>
void trace_streams(const Ray* rays, std::size_t count, Index&& index, TraceSingles&& trace_singles,
                   TraceStream&& trace_stream) {
  std::size_t singles = 0;  // the first ray not yet traced
  int failed = 0;
  for (std::size_t i = 0; i < count && failed < kStreamAttempts;) {
    std::size_t run = 1;
    const Ray& first = rays[index(i)];
    if (streams(first)) {
      const int octant = ray_octant(first);
      while (run < std::size_t(kStreamRays) && i + run < count && streams(rays[index(i + run)]) &&
             ray_octant(rays[index(i + run)]) == octant)
        ++run;
      if (run >= std::size_t(kStreamMinRays)) {
        if (coherent_directions(int(run), [&](int k) -> const Ray& { return rays[index(i + std::size_t(k))]; })) {
          if (singles < i) trace_singles(singles, i - singles);
          const bool shared = trace_stream(octant, i, int(run)) >= kStreamMinRaysPerNode;
          singles = i + run;
          failed = shared ? 0 : failed + 1;
        } else {
          ++failed;
        }
      }
    }
    i += run;
  }
  if (singles < count) trace_singles(singles, count - singles);
}

template <int Width, WideLeaves kLeaves, class Test>
[[gnu::always_inline]] inline float stream_closest_for_octant(int octant, const WideBvh<Width>& bvh, const Ray* rays,
                                                              const std::uint32_t* index, int count, Hit* hits) {
  switch (octant) {
    case 0: return stream_closest<Width, kLeaves, Test, 0>(bvh, rays, index, count, hits);
    case 1: return stream_closest<Width, kLeaves, Test, 1>(bvh, rays, index, count, hits);
    case 2: return stream_closest<Width, kLeaves, Test, 2>(bvh, rays, index, count, hits);
    case 3: return stream_closest<Width, kLeaves, Test, 3>(bvh, rays, index, count, hits);
    case 4: return stream_closest<Width, kLeaves, Test, 4>(bvh, rays, index, count, hits);
    case 5: return stream_closest<Width, kLeaves, Test, 5>(bvh, rays, index, count, hits);
    case 6: return stream_closest<Width, kLeaves, Test, 6>(bvh, rays, index, count, hits);
    default: return stream_closest<Width, kLeaves, Test, 7>(bvh, rays, index, count, hits);
  }
}

// One ray at a time, rays[order[i]] (order null: rays[i]). In traversal
// order the rays are scattered over the caller's arrays: the rays and
// result slots a few steps ahead are prefetched.
inline constexpr std::size_t kOrderedPrefetchDistance = 8;

template <int Width, WideLeaves kLeaves>
[[gnu::noinline]] void intersect_rays_one_by_one(const WideBvh<Width>& bvh, TriangleTest test, const Ray* rays,
                                                 const std::uint32_t* order, std::size_t count, Hit* hits) {
  if (!order) {
    intersect_rays<Width, kLeaves>(bvh, test, rays, hits, count);
    return;
  }
  NoTraversalCounters counters;
  for (std::size_t i = 0; i < count; ++i) {
    if (i + kOrderedPrefetchDistance < count) {
      __builtin_prefetch(rays + order[i + kOrderedPrefetchDistance]);
      __builtin_prefetch(hits + order[i + kOrderedPrefetchDistance], 1);
    }
    hits[order[i]] = test == TriangleTest::moller_trumbore
                         ? trace_closest<Width, kLeaves, MollerTrumboreTest>(bvh, rays[order[i]], counters)
                         : trace_closest<Width, kLeaves, WatertightTest>(bvh, rays[order[i]], counters);
  }
}

template <int Width, WideLeaves kLeaves>
[[gnu::noinline]] void occluded_rays_one_by_one(const WideBvh<Width>& bvh, TriangleTest test, const Ray* rays,
                                                const std::uint32_t* order, std::size_t count,
                                                std::uint8_t* occluded) {
  if (!order) {
    occluded_rays<Width, kLeaves>(bvh, test, rays, occluded, count);
    return;
  }
  for (std::size_t i = 0; i < count; ++i) {
    if (i + kOrderedPrefetchDistance < count) {
      __builtin_prefetch(rays + order[i + kOrderedPrefetchDistance]);
      __builtin_prefetch(occluded + order[i + kOrderedPrefetchDistance], 1);
    }
    occluded[order[i]] = test == TriangleTest::moller_trumbore
                             ? trace_any<Width, kLeaves, MollerTrumboreTest>(bvh, rays[order[i]])
                             : trace_any<Width, kLeaves, WatertightTest>(bvh, rays[order[i]]);
  }
}

// The batch entry points of the streams (wide_kernels.hpp): rays[order[i]]
// for i < count (order null: rays[i]), results to each ray's index.
template <int Width, WideLeaves kLeaves>
void intersect_rays_ordered(const WideBvh<Width>& bvh, TriangleTest test, const Ray* rays,
                            const std::uint32_t* order, std::size_t count, Hit* hits) {
  if (test == TriangleTest::moller_trumbore || bvh.empty()) {
    intersect_rays_one_by_one<Width, kLeaves>(bvh, test, rays, order, count, hits);
    return;
  }
  std::uint32_t identity[kStreamRays];
  trace_streams(
      rays, count, [&](std::size_t i) -> std::uint32_t { return order ? order[i] : std::uint32_t(i); },
      [&](std::size_t first, std::size_t n) {
        if (order) {
          intersect_rays_one_by_one<Width, kLeaves>(bvh, test, rays, order + first, n, hits);
        } else {
          intersect_rays_one_by_one<Width, kLeaves>(bvh, test, rays + first, nullptr, n, hits + first);
        }
      },
      [&](int octant, std::size_t first, int n) {
        if (!order)
          for (int k = 0; k < n; ++k) identity[k] = std::uint32_t(first) + std::uint32_t(k);
        return stream_closest_for_octant<Width, kLeaves, WatertightTest>(octant, bvh, rays, order ? order + first : identity,
                                                                n, hits);
      });
}

// Any hit: ordered, one ray at a time. Streams of shadow rays towards one
// light measured 5% slower than the rays one by one (armadillo, bunny00):
// an any-hit walk stops at its first hit and takes no nearest-first order,
// so sharing the node fetches saved less than the masks cost.
template <int Width, WideLeaves kLeaves>
void occluded_rays_ordered(const WideBvh<Width>& bvh, TriangleTest test, const Ray* rays,
                            const std::uint32_t* order, std::size_t count, std::uint8_t* occluded) {
  occluded_rays_one_by_one<Width, kLeaves>(bvh, test, rays, order, count, occluded);
}
