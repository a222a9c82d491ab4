// The wide BVH's leaf tests: WatertightTest on a pack of four triangles in
// SIMD, operation for operation the scalar test (so t, u and v are
// bit-identical), and Moller-Trumbore per lane. Included by wide_kernel.hpp
// inside its instruction-set namespace; see there.
#pragma once
// (no includes: see wide_kernel.hpp)

// The watertight test's per-ray shear, splatted for four lanes.
struct PackRay {
  // Zeroed, not left uninitialized: GCC cannot see that prepare() always
  // runs before the first use (-Wmaybe-uninitialized).
  WatertightTest::RayData scalar{};
  int kx = 0, ky = 0, kz = 0;
  Float4 org_kx{}, org_ky{}, org_kz{}, shear_x{}, shear_y{}, scale_z{};

  [[gnu::always_inline]] void prepare(const Ray& ray) {
    scalar = WatertightTest::RayData(ray);
    kx = scalar.kx, ky = scalar.ky, kz = scalar.kz;
    org_kx = splat<Float4>(scalar.org[kx]);
    org_ky = splat<Float4>(scalar.org[ky]);
    org_kz = splat<Float4>(scalar.org[kz]);
    shear_x = splat<Float4>(scalar.shear_x);
    shear_y = splat<Float4>(scalar.shear_y);
    scale_z = splat<Float4>(scalar.scale_z);
  }
};

struct PackHits {
  Float4 t, u, v;
  unsigned hits;   // lanes the SIMD test accepted
  unsigned exact;  // lanes that need WatertightTest's double path
};

[[gnu::always_inline]] inline Float4 load_row(const float (&row)[kPackWidth]) { return load<Float4>(row); }

// WatertightTest::intersect on four triangles, operation for operation.
[[gnu::always_inline]] inline PackHits intersect_pack_watertight(const TrianglePack& pack, const PackRay& ray,
                                                                 float tmin, float tmax) {
  const Int4 ids = load_int4(pack.id);
  const Int4 valid = ids != Int4{-1, -1, -1, -1};  // kInvalidPrim marks an unused lane
  const Float4 a_x = load_row(pack.v0[ray.kx]) - ray.org_kx, a_y = load_row(pack.v0[ray.ky]) - ray.org_ky,
               a_z = load_row(pack.v0[ray.kz]) - ray.org_kz;
  const Float4 b_x = load_row(pack.v1[ray.kx]) - ray.org_kx, b_y = load_row(pack.v1[ray.ky]) - ray.org_ky,
               b_z = load_row(pack.v1[ray.kz]) - ray.org_kz;
  const Float4 c_x = load_row(pack.v2[ray.kx]) - ray.org_kx, c_y = load_row(pack.v2[ray.ky]) - ray.org_ky,
               c_z = load_row(pack.v2[ray.kz]) - ray.org_kz;
  const Float4 ax = a_x - ray.shear_x * a_z, ay = a_y - ray.shear_y * a_z;
  const Float4 bx = b_x - ray.shear_x * b_z, by = b_y - ray.shear_y * b_z;
  const Float4 cx = c_x - ray.shear_x * c_z, cy = c_y - ray.shear_y * c_z;
  const Float4 u = cx * by - cy * bx;
  const Float4 v = ax * cy - ay * cx;
  const Float4 w = bx * ay - by * ax;
  // needs_exact: |weight| outside [2^-100, 2^100], or NaN. Counted in the
  // bits of |weight| above those of 2^-100, unsigned (smaller weights wrap
  // round to the top, and a NaN's bits lie above infinity's), that is the
  // largest of the three weights above 200 binades.
  const UInt4 low_bits = splat_uint4((127u - 100u) << 23), binades = splat_uint4(200u << 23);
  const UInt4 largest = unsigned_max(unsigned_max(as_uint4(absolute(u)) - low_bits, as_uint4(absolute(v)) - low_bits),
                                     as_uint4(absolute(w)) - low_bits);
  const Int4 in_float = reinterpret_cast<Int4>(largest <= binades);
  // Signs mixed: a weight below zero and one above. A lane with a NaN
  // weight (which min and max may drop) is never accepted here: in_float
  // sends it to the exact test.
  const Float4 zero = splat<Float4>(0.0f);
  const Int4 mixed_signs = (min_keep(min_keep(u, v), w) < zero) & (max_keep(max_keep(u, v), w) > zero);
  const Float4 det = u + v + w;
  const Float4 az = ray.scale_z * a_z, bz = ray.scale_z * b_z, cz = ray.scale_z * c_z;
  const Float4 scaled_t = u * az + v * bz + w * cz;
  const Float4 inv_det = splat<Float4>(1.0f) / det;
  const Float4 t = scaled_t * inv_det;
  const Int4 in_range = (t >= splat<Float4>(tmin)) & (t <= splat<Float4>(tmax));
  PackHits result;
  result.t = t;
  result.u = v * inv_det;
  result.v = w * inv_det;
  result.hits = mask_bits(valid & in_float & ~mixed_signs & in_range);
  result.exact = mask_bits(valid & ~in_float);
  return result;
}

// An index pack's triangles with their corners read from the mesh, as the
// vertex layout stores them (unused lanes zero), so that one leaf test serves
// both layouts. Out of line: it is the compact layout's cost, and keeps
// the walks' code as small as the vertex layout's.
[[gnu::noinline]] inline void gather_pack(const IndexPack& ids, const Vec3f* positions,
                                          const std::array<std::uint32_t, 3>* indices, TrianglePack& pack) {
  for (int lane = 0; lane < kPackWidth; ++lane) {
    const std::uint32_t id = ids.id[lane];
    pack.id[lane] = id;
    if (id == kInvalidPrim) {
      for (int axis = 0; axis < 3; ++axis) pack.v0[axis][lane] = pack.v1[axis][lane] = pack.v2[axis][lane] = 0.0f;
      continue;
    }
    const std::array<std::uint32_t, 3>& corners = indices[id];
    const Vec3f &a = positions[corners[0]], &b = positions[corners[1]], &c = positions[corners[2]];
    for (int axis = 0; axis < 3; ++axis) {
      pack.v0[axis][lane] = a[axis];
      pack.v1[axis][lane] = b[axis];
      pack.v2[axis][lane] = c[axis];
    }
  }
}

// The p-th pack of the leaf whose first pack is `first` as the leaf test
// reads it: in place, or gathered into `gathered` from the mesh. The layout
// is a template parameter of the walks, so the vertex layout's code is what
// it would be without the compact one.
template <int Width, WideLeaves kLeaves>
[[gnu::always_inline]] inline const TrianglePack& leaf_pack(const WideBvh<Width>& bvh, std::uint32_t first,
                                                            std::uint32_t p, TrianglePack& gathered) {
  if constexpr (kLeaves == WideLeaves::vertex_packs) {
    (void)gathered;
    return bvh.pack(first, p);
  } else {
    gather_pack(bvh.index_pack(first, p), bvh.positions, bvh.indices, gathered);
    return gathered;
  }
}

// All `packs` packs of a leaf, in place or gathered into `gathered` (room
// for ChildRef::kMaxPacksPerLeaf).
template <int Width, WideLeaves kLeaves>
[[gnu::always_inline]] inline const TrianglePack* leaf_packs(const WideBvh<Width>& bvh, std::uint32_t first,
                                                             std::uint32_t packs, TrianglePack* gathered) {
  if constexpr (kLeaves == WideLeaves::vertex_packs) {
    (void)packs, (void)gathered;
    return &bvh.pack(first, 0);  // consecutive: a pack is a whole number of blocks
  } else {
    for (std::uint32_t p = 0; p < packs; ++p)
      gather_pack(bvh.index_pack(first, p), bvh.positions, bvh.indices, gathered[p]);
    return gathered;
  }
}

// Where the leaf whose first pack is `first` begins, for prefetching.
template <int Width, WideLeaves kLeaves>
[[gnu::always_inline]] inline const char* leaf_address(const WideBvh<Width>& bvh, std::uint32_t first) {
  if constexpr (kLeaves == WideLeaves::vertex_packs) {
    return reinterpret_cast<const char*>(bvh.blocks.data() + first);
  } else {
    return reinterpret_cast<const char*>(&bvh.index_pack(first, 0));
  }
}

// The leaf tests, one per triangle test. Moller-Trumbore (not the default)
// runs the scalar test per lane; watertight runs the SIMD one above.
template <class Test>
struct LeafTester;

template <>
struct LeafTester<WatertightTest> {
  // Made at the first leaf: most incoherent rays of an open scene reach none.
  const Ray& source;
  mutable bool prepared = false;
  mutable PackRay prepared_ray;
  explicit LeafTester(const Ray& r) : source(r) {}
  [[gnu::always_inline]] const PackRay& pack_ray() const {
    if (!prepared) {
      prepared_ray.prepare(source);
      prepared = true;
    }
    return prepared_ray;
  }

  // Lowers tmax and sets hit on every preferred hit the filter accepts
  // (rtaccel/hit_filter.hpp; t_scale maps t to the caller's units); true if
  // there was one.
  template <class Filter>
  [[gnu::always_inline]] bool closest(const TrianglePack& pack, float tmin, float& tmax, Hit& hit,
                                      const Filter& filter, float t_scale) const {
    const PackRay& ray = pack_ray();
    const PackHits lanes = intersect_pack_watertight(pack, ray, tmin, tmax);
    bool found = false;
    for (unsigned bits = lanes.hits; bits != 0; bits &= bits - 1) {
      const int lane = __builtin_ctz(bits);
      const float t = lanes.t[lane];
      if (t <= tmax && is_preferred_hit(t, pack.id[lane], tmax, hit.prim) &&
          filter_accepts(filter, t, t_scale, pack.id[lane], lanes.u[lane], lanes.v[lane])) {
        tmax = t;
        hit = {t, pack.id[lane], lanes.u[lane], lanes.v[lane]};
        found = true;
      }
    }
    for (unsigned bits = lanes.exact; bits != 0; bits &= bits - 1) {
      const int lane = __builtin_ctz(bits);
      TriangleHit candidate;
      if (WatertightTest::intersect(pack.vertices(lane), ray.scalar, tmin, tmax, candidate) &&
          is_preferred_hit(candidate.t, pack.id[lane], tmax, hit.prim) &&
          filter_accepts(filter, candidate.t, t_scale, pack.id[lane], candidate.u, candidate.v)) {
        tmax = candidate.t;
        hit = {candidate.t, pack.id[lane], candidate.u, candidate.v};
        found = true;
      }
    }
    return found;
  }

  template <class Filter>
  [[gnu::always_inline]] bool any(const TrianglePack& pack, float tmin, float tmax, const Filter& filter,
                                  float t_scale) const {
    const PackRay& ray = pack_ray();
    const PackHits lanes = intersect_pack_watertight(pack, ray, tmin, tmax);
    if constexpr (Filter::kActive) {
      for (unsigned bits = lanes.hits; bits != 0; bits &= bits - 1) {
        const int lane = __builtin_ctz(bits);
        if (filter_accepts(filter, lanes.t[lane], t_scale, pack.id[lane], lanes.u[lane], lanes.v[lane])) return true;
      }
    } else if (lanes.hits != 0) {
      return true;
    }
    for (unsigned bits = lanes.exact; bits != 0; bits &= bits - 1) {
      const int lane = __builtin_ctz(bits);
      TriangleHit candidate;
      if (WatertightTest::intersect(pack.vertices(lane), ray.scalar, tmin, tmax, candidate) &&
          filter_accepts(filter, candidate.t, t_scale, pack.id[lane], candidate.u, candidate.v))
        return true;
    }
    return false;
  }
};

template <>
struct LeafTester<MollerTrumboreTest> {
  MollerTrumboreTest::RayData ray;
  explicit LeafTester(const Ray& r) : ray(r) {}

  template <class Filter>
  bool closest(const TrianglePack& pack, float tmin, float& tmax, Hit& hit, const Filter& filter,
               float t_scale) const {
    bool found = false;
    for (int lane = 0; lane < kPackWidth; ++lane) {
      TriangleHit candidate;
      if (pack.id[lane] != kInvalidPrim &&
          MollerTrumboreTest::intersect(pack.vertices(lane), ray, tmin, tmax, candidate) &&
          is_preferred_hit(candidate.t, pack.id[lane], tmax, hit.prim) &&
          filter_accepts(filter, candidate.t, t_scale, pack.id[lane], candidate.u, candidate.v)) {
        tmax = candidate.t;
        hit = {candidate.t, pack.id[lane], candidate.u, candidate.v};
        found = true;
      }
    }
    return found;
  }
  template <class Filter>
  bool any(const TrianglePack& pack, float tmin, float tmax, const Filter& filter, float t_scale) const {
    for (int lane = 0; lane < kPackWidth; ++lane) {
      TriangleHit candidate;
      if (pack.id[lane] != kInvalidPrim &&
          MollerTrumboreTest::intersect(pack.vertices(lane), ray, tmin, tmax, candidate) &&
          filter_accepts(filter, candidate.t, t_scale, pack.id[lane], candidate.u, candidate.v))
        return true;
    }
    return false;
  }
};
