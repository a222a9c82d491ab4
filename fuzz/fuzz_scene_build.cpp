// fuzz_scene_build: a fuzzed sequence of scene edits (meshes owned and viewed,
// instances of two child scenes, transforms from ordinary to NaN, infinite,
// singular, huge and tiny, vertex moves including to NaN, masks, disables,
// removes, commits that must fail) applied to rtaccel::Scene, with a model of
// every scene kept in the harness. After each successful commit the scene is
// traced and checked against its model: every committed mesh, carried into
// world space in double and merged into one flat mesh, traced by the naive
// accelerator (one flat mesh per ray mask). A failed commit must throw
// SceneError exactly when the model says it must, and leave every answer bit
// for bit as it was.
//
// The oracle. Scene and flat mesh round differently: the scene carries each
// ray into object space in float, the flat mesh has rounded world vertices.
// So answers are compared up to a bound on that rounding, per instance:
//   delta = 2^-16 * (cond(A) * (|o| + |b| + t |d|) + |A| |v| + |w|) + 2^-120
// (max norms; A the instance's 3x3 part, b its translation, cond(A) = |A|
// |A^-1|, v the object and w the world vertices, o and d the ray): about 2^8
// times the float rounding of the transforms and the triangle tests. A hit is
// robust when it lies at least 4 delta / cos(angle to the normal) from every
// edge of its (world) triangle, the angle's cosine is at least 2^-12, and t
// lies at least the slack below inside [tmin, tmax]; slack = 4 delta /
// (cos |d|) + 2^-16 t is how far t may move. Then:
// - both hit: the same (inst, geom, prim), or t within the slack; otherwise
//   the nearer of the two hits must not be robust (a ray that grazes an edge
//   of a silhouette may pass it in one and hit it in the other);
// - one hits: that hit must not be robust;
// - occluded() says exactly whether intersect() hit;
// - a hit names an enabled, unmasked triangle valid in object space, lies
//   within [tmin, tmax] and has barycentric weights in [0, 1].
// An instance whose valid triangles do not all stay valid in float once
// carried into world space (overflow to infinity, underflow to a point) is
// not faithfully in the flat mesh: its hits, and the flat mesh's hits on it,
// are never robust, so they are checked only for plausibility (the rules
// above still hold a robust hit elsewhere against them).
//
// Three cases (tests/core/scene_update_test.cpp) are tolerated
// unless RTACCEL_FUZZ_SCENE_STRICT=1, so that the fuzzer keeps looking past
// them. 1: a commit moves an owned mesh's copy away when it refits it, so a
// later update_vertices throws (the harness keeps that mesh where it is, as
// the scene does), and a commit that fails after an update has emptied the
// mesh (the harness checks hits on it for plausibility only from then on).
// 2: a query of the top scene after a child's commit refitted a mesh it
// instances, before the top scene commits again, sees the refitted mesh
// through the old box (those queries are not checked; after any other child
// commit the top scene must answer bit for bit as before). 3: a child whose
// meshes have lost their last valid triangle gets its old box back at its
// next commit, so the top scene's commit over it succeeds instead of
// failing as for an empty scene (it then holds no triangles of it).
//
// The input: see decode notes at each read (every byte string is a valid
// program; bytes past the end read as zero). RTACCEL_FUZZ_SHOW=1 prints the
// program as it runs.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/scene.hpp"

namespace {

using namespace rtaccel;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kMax = std::numeric_limits<float>::max();

constexpr std::size_t kMaxOps = 48;
constexpr std::size_t kMaxMeshesPerScene = 4;
constexpr std::size_t kMaxInstances = 8;
constexpr std::size_t kMaxVertices = 16;
constexpr std::size_t kMaxTriangles = 24;
constexpr std::size_t kFuzzedRays = 8;
constexpr std::size_t kAimedRays = 40;

bool show() {
  static const bool enabled = std::getenv("RTACCEL_FUZZ_SHOW") != nullptr;
  return enabled;
}
// Holds the scene to the two known findings as well (docs/fuzzing.md).
bool strict() {
  static const bool enabled = std::getenv("RTACCEL_FUZZ_SCENE_STRICT") != nullptr;
  return enabled;
}

class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool at_end() const { return pos_ >= size_; }
  std::uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  float f32() {
    std::uint32_t bits = 0;
    for (int i = 0; i < 4; ++i) bits |= std::uint32_t{u8()} << (8 * i);
    return std::bit_cast<float>(bits);
  }
  // An int8 on a quarter-unit lattice; -128..-121 are NaN, +inf, -inf,
  // FLT_MAX, -FLT_MAX, the smallest denormal, 1e-30 and 1e30.
  float lattice() {
    static constexpr std::array<float, 8> kSpecial = {
        kNaN, kInf, -kInf, kMax, -kMax, std::numeric_limits<float>::denorm_min(), 1e-30f, 1e30f};
    const auto s = static_cast<std::int8_t>(u8());
    if (s < -120) return kSpecial[static_cast<std::size_t>(s + 128)];
    return static_cast<float>(s) * 0.25f;
  }
  // A lattice value without the specials: -32..31.75.
  float plain() { return static_cast<float>(static_cast<std::int8_t>(u8())) * 0.25f; }
  Vec3f lattice_vec() {
    const float x = lattice(), y = lattice();
    return {x, y, lattice()};
  }
  Vec3f plain_vec() {
    const float x = plain(), y = plain();
    return {x, y, plain()};
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz_scene_build: oracle: %s\n", what.c_str());
  std::abort();
}

std::string hex(float f) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%a", static_cast<double>(f));
  return buffer;
}
std::string describe(const Ray& r) {
  return "org (" + hex(r.org.x) + ", " + hex(r.org.y) + ", " + hex(r.org.z) + ") dir (" + hex(r.dir.x) + ", " +
         hex(r.dir.y) + ", " + hex(r.dir.z) + ") t [" + hex(r.tmin) + ", " + hex(r.tmax) + "]";
}
std::string describe(const Hit& h) {
  if (!h.is_hit()) return "miss";
  return "inst " + std::to_string(h.inst) + " geom " + std::to_string(h.geom) + " prim " + std::to_string(h.prim) +
         " t " + hex(h.t) + " u " + hex(h.u) + " v " + hex(h.v);
}
bool same_bits(const Hit& a, const Hit& b) {
  return std::bit_cast<std::uint32_t>(a.t) == std::bit_cast<std::uint32_t>(b.t) && a.prim == b.prim &&
         std::bit_cast<std::uint32_t>(a.u) == std::bit_cast<std::uint32_t>(b.u) &&
         std::bit_cast<std::uint32_t>(a.v) == std::bit_cast<std::uint32_t>(b.v) && a.geom == b.geom &&
         a.inst == b.inst;
}

// ---------------------------------------------------------------------------
// The model.

struct MeshModel {
  GeometryId id = 0;
  bool view = false;
  bool enabled = true, removed = false;
  std::uint32_t mask = 0xFFFFFFFFu;
  std::vector<Vec3f> positions;  // an owned mesh's current copy
  std::vector<Vec3f> rest;       // the positions it was added with
  bool pending = false;          // an owned mesh's update_vertices since the last commit
  // Known finding 1 (tolerated unless strict): a failed commit of the top
  // scene may have emptied an owned mesh with a pending update; from then on
  // the harness cannot tell what the scene holds of it.
  bool uncertain = false;
  std::vector<std::array<std::uint32_t, 3>> indices;
  // A view's arrays: allocated once, never resized (the scene reads them in
  // place), 4 floats per vertex and 4 words per triangle.
  std::vector<float> view_vertices;
  std::vector<std::uint32_t> view_indices;

  std::vector<Vec3f> current() const {
    if (!view) return positions;
    std::vector<Vec3f> out(positions.size());
    for (std::size_t i = 0; i < out.size(); ++i)
      out[i] = {view_vertices[4 * i], view_vertices[4 * i + 1], view_vertices[4 * i + 2]};
    return out;
  }
  void set(const std::vector<Vec3f>& moved) {
    if (!view) {
      positions = moved;
      return;
    }
    for (std::size_t i = 0; i < moved.size(); ++i) {
      view_vertices[4 * i] = moved[i].x;
      view_vertices[4 * i + 1] = moved[i].y;
      view_vertices[4 * i + 2] = moved[i].z;
    }
  }
};

// One mesh as a commit saw it.
struct CommittedMesh {
  GeometryId geom;
  std::uint32_t mask;
  TriangleMesh mesh;
  bool uncertain = false;
};

// The scenes the top scene may instance: kinds 0 and 1 are the fuzzed child
// scenes; 2 a scene holding an instance (nesting is refused), 3 a scene never
// committed, 4 a scene committed empty.

struct SceneModel {
  std::shared_ptr<Scene> scene;
  std::vector<std::unique_ptr<MeshModel>> meshes;
  std::optional<std::vector<CommittedMesh>> committed;  // as of the last successful commit
};

struct InstanceModel {
  GeometryId id = 0;
  int child = 0;
  Transform3x4 transform;
  std::uint32_t mask = 0xFFFFFFFFu;
  std::uint32_t user_id = 0;
  bool enabled = true, removed = false;
};

struct CommittedInstance {
  std::uint32_t user_id, mask;
  Transform3x4 transform;
  std::vector<CommittedMesh> meshes;  // the child as the top scene's commit saw it
};

struct TopCommit {
  std::vector<CommittedMesh> own;
  std::vector<CommittedInstance> instances;
};

std::vector<CommittedMesh> snapshot(const SceneModel& model) {
  std::vector<CommittedMesh> out;
  for (const auto& mesh : model.meshes) {
    if (mesh->removed || !mesh->enabled) continue;
    CommittedMesh c{mesh->id, mesh->mask, {}, mesh->uncertain};
    c.mesh.positions = mesh->current();
    c.mesh.indices = mesh->indices;
    out.push_back(std::move(c));
  }
  return out;
}

bool has_valid_triangle(const std::vector<CommittedMesh>& meshes) {
  for (const CommittedMesh& m : meshes)
    if (m.mesh.count_valid() > 0) return true;
  return false;
}

// ---------------------------------------------------------------------------
// Transforms.

Transform3x4 rotation(Vec3f axis, double angle, const std::array<double, 3>& scale, Vec3f offset) {
  double x = axis.x, y = axis.y, z = axis.z;
  const double n = std::sqrt(x * x + y * y + z * z);
  if (!(n > 0) || !std::isfinite(n)) x = 0, y = 0, z = 1;
  else x /= n, y /= n, z /= n;
  const double c = std::cos(angle), s = std::sin(angle), k = 1.0 - c;
  const double r[3][3] = {{c + x * x * k, x * y * k - z * s, x * z * k + y * s},
                          {y * x * k + z * s, c + y * y * k, y * z * k - x * s},
                          {z * x * k - y * s, z * y * k + x * s, c + z * z * k}};
  Transform3x4 t;
  for (int row = 0; row < 3; ++row) {
    for (int column = 0; column < 3; ++column)
      t.m[row * 4 + column] = static_cast<float>(r[row][column] * scale[column]);
    t.m[row * 4 + 3] = offset[row];
  }
  return t;
}

double scale_value(std::uint8_t b) {
  static constexpr std::array<double, 16> kScales = {1,     2,     0.5,   3,     1e-3,  1e3,   1e-10, 1e10,
                                                     1e-20, 1e20,  1e-30, 1e30,  1e-38, 1e38,  -1,    0.1};
  return kScales[b % kScales.size()];
}

// u8 kind % 8: 0 identity; 1 translation (lattice); 2 rotation (axis: 3
// plain, angle: u8 / 256 turns) times a uniform scale (u8, scale_value) plus
// a translation; 3 the same with three scales; 4 twelve raw floats; 5 a
// kind-2 transform with element u8 % 12 set to lattice(); 6 a kind-2
// transform made singular (u8: a zero row, two equal rows, a row a multiple
// of another, all zero); 7 twelve lattice values.
Transform3x4 decode_transform(ByteReader& in) {
  const std::uint8_t kind = in.u8() % 8;
  auto turned = [&] {
    const Vec3f axis = in.plain_vec();
    const double angle = 6.283185307179586 * in.u8() / 256.0;
    const double s = scale_value(in.u8());
    return rotation(axis, angle, {s, s, s}, in.plain_vec());
  };
  Transform3x4 t;
  switch (kind) {
    case 0: break;
    case 1: {
      const Vec3f offset = in.lattice_vec();
      t.m[3] = offset.x, t.m[7] = offset.y, t.m[11] = offset.z;
      break;
    }
    case 2: t = turned(); break;
    case 3: {
      const Vec3f axis = in.plain_vec();
      const double angle = 6.283185307179586 * in.u8() / 256.0;
      const double sx = scale_value(in.u8()), sy = scale_value(in.u8()), sz = scale_value(in.u8());
      t = rotation(axis, angle, {sx, sy, sz}, in.plain_vec());
      break;
    }
    case 4:
      for (float& e : t.m) e = in.f32();
      break;
    case 5: {
      t = turned();
      const std::uint8_t element = in.u8() % 12;
      t.m[element] = in.lattice();
      break;
    }
    case 6: {
      t = turned();
      const std::uint8_t how = in.u8();
      const int row = how % 3, other = (row + 1 + (how >> 2) % 2) % 3;
      for (int c = 0; c < 3; ++c) {
        float& e = t.m[row * 4 + c];
        switch ((how >> 4) % 4) {
          case 0: e = 0; break;
          case 1: e = t.m[other * 4 + c]; break;
          case 2: e = 3.0f * t.m[other * 4 + c]; break;
          default: t.m[0 * 4 + c] = t.m[1 * 4 + c] = t.m[2 * 4 + c] = 0; break;
        }
      }
      break;
    }
    default:
      for (float& e : t.m) e = in.lattice();
      break;
  }
  return t;
}

std::string describe(const Transform3x4& t) {
  std::string out = "[";
  for (int i = 0; i < 12; ++i) out += (i ? (i % 4 == 0 ? "; " : " ") : "") + hex(t.m[i]);
  return out + "]";
}

struct Affine {
  double a[3][3];
  double b[3];
};
Affine affine_of(const Transform3x4& t) {
  Affine out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.a[r][c] = t.m[r * 4 + c];
    out.b[r] = t.m[r * 4 + 3];
  }
  return out;
}
double norm_inf(const double a[3][3]) {
  double best = 0;
  for (int r = 0; r < 3; ++r) best = std::max(best, std::fabs(a[r][0]) + std::fabs(a[r][1]) + std::fabs(a[r][2]));
  return best;
}
double determinant(const double a[3][3]) {
  return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
         a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
}
// cond(A) in the max norm, infinite where A is singular.
double condition(const Affine& t) {
  const auto& a = t.a;
  const double det = determinant(a);
  if (det == 0 || !std::isfinite(det)) return kInf;
  double inv[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      inv[r][c] = (a[r1][c1] * a[r2][c2] - a[r1][c2] * a[r2][c1]) / det;
    }
  return norm_inf(a) * norm_inf(inv);
}

bool all_finite(const Transform3x4& t) {
  for (float e : t.m)
    if (!std::isfinite(e)) return false;
  return true;
}

Vec3f to_world(const Affine& t, Vec3f p, bool& overflow) {
  Vec3f out;
  for (int r = 0; r < 3; ++r) {
    const double w = t.a[r][0] * p.x + t.a[r][1] * p.y + t.a[r][2] * p.z + t.b[r];
    if (!(std::fabs(w) <= kMax)) overflow = true;
    out[r] = static_cast<float>(w);
  }
  return out;
}

// ---------------------------------------------------------------------------
// The flat mesh of a committed state, and the check of a scene against it.

struct Owner {
  std::uint32_t inst, geom, prim;
  auto key() const { return std::tie(inst, geom, prim); }
  bool operator<(const Owner& o) const { return key() < o.key(); }
};

struct Placement {
  double cond = 1, a_norm = 1, b_norm = 0, v_norm = 0, w_norm = 0;
  bool faithful = true;
};

struct FlatTriangle {
  Vec3f v0, v1, v2;
  std::size_t placement;
};

struct Flat {
  std::vector<Placement> placements;
  std::map<Owner, FlatTriangle> triangles;  // every object-valid triangle, carried into world space
  // The instance's and the mesh's masks: a ray sees the triangle when its
  // mask shares a bit with each.
  std::map<Owner, std::pair<std::uint32_t, std::uint32_t>> masks;
  bool visible(const Owner& owner, std::uint32_t ray_mask) const {
    const auto& [instance_mask, mesh_mask] = masks.at(owner);
    return (instance_mask & ray_mask) != 0 && (mesh_mask & ray_mask) != 0;
  }
  // One naive structure per ray mask over the triangles it can see.
  struct Masked {
    std::uint32_t ray_mask;
    std::unique_ptr<Accelerator> naive;
    std::vector<Owner> owner;  // flat triangle -> where it came from
  };
  std::vector<Masked> masked;
  Aabb world_bounds;
  std::vector<Vec3f> targets;    // vertices, edge midpoints and centroids of faithful flat triangles
  std::vector<Vec3f> centroids;  // of at most kAimedRays of them, spread over all
  std::vector<Vec3f> normals;    // of those: rays come in along them
};

double max_abs(Vec3f v) { return std::max({std::fabs(double(v.x)), std::fabs(double(v.y)), std::fabs(double(v.z))}); }

void add_meshes(Flat& flat, const std::vector<CommittedMesh>& meshes, std::uint32_t inst, std::uint32_t inst_mask,
                const Transform3x4* transform) {
  Placement transformed;
  Affine affine = affine_of(Transform3x4::identity());
  if (transform != nullptr) {
    affine = affine_of(*transform);
    transformed.cond = condition(affine);
    transformed.a_norm = norm_inf(affine.a);
    transformed.b_norm = std::max({std::fabs(affine.b[0]), std::fabs(affine.b[1]), std::fabs(affine.b[2])});
  }
  for (const CommittedMesh& m : meshes) {
    const std::size_t index = flat.placements.size();
    flat.placements.push_back(transformed);
    Placement& placement = flat.placements.back();
    placement.faithful = !m.uncertain;
    for (std::size_t i = 0; i < m.mesh.triangle_count(); ++i) {
      if (m.mesh.classify(i) != TriangleFlag::valid) continue;
      const TriangleVertices object = m.mesh.vertices(i);
      bool overflow = false;
      FlatTriangle t{to_world(affine, object.v0, overflow), to_world(affine, object.v1, overflow),
                     to_world(affine, object.v2, overflow), index};
      TriangleMesh one;
      one.positions = {t.v0, t.v1, t.v2};
      one.indices = {{0, 1, 2}};
      if (overflow || one.classify(0) != TriangleFlag::valid) placement.faithful = false;
      placement.v_norm = std::max({placement.v_norm, max_abs(object.v0), max_abs(object.v1), max_abs(object.v2)});
      placement.w_norm = std::max({placement.w_norm, max_abs(t.v0), max_abs(t.v1), max_abs(t.v2)});
      const Owner owner{inst, m.geom, static_cast<std::uint32_t>(i)};
      flat.triangles[owner] = t;
      flat.masks[owner] = {inst_mask, m.mask};
    }
  }
}

constexpr std::array<std::uint32_t, 3> kRayMasks = {0xFFFFFFFFu, 0x1u, 0x2u};

Flat flatten(const TopCommit& commit, TriangleTest test) {
  Flat flat;
  add_meshes(flat, commit.own, kInvalidId, 0xFFFFFFFFu, nullptr);
  for (const CommittedInstance& instance : commit.instances)
    add_meshes(flat, instance.meshes, instance.user_id, instance.mask, &instance.transform);
  BuildOptions options;
  options.accel = "naive";
  options.threads = 1;
  options.triangle_test = test;
  for (const std::uint32_t ray_mask : kRayMasks) {
    Flat::Masked masked{ray_mask, nullptr, {}};
    TriangleMesh mesh;
    for (const auto& [owner, t] : flat.triangles) {
      if (!flat.visible(owner, ray_mask)) continue;
      const auto base = static_cast<std::uint32_t>(mesh.positions.size());
      mesh.positions.insert(mesh.positions.end(), {t.v0, t.v1, t.v2});
      mesh.indices.push_back({base, base + 1, base + 2});
      masked.owner.push_back(owner);
    }
    masked.naive = make_accelerator(mesh, options);
    flat.masked.push_back(std::move(masked));
  }
  std::vector<const FlatTriangle*> faithful;
  for (const auto& [owner, t] : flat.triangles) {
    if (!flat.placements[t.placement].faithful) continue;
    faithful.push_back(&t);
    flat.world_bounds.extend(t.v0), flat.world_bounds.extend(t.v1), flat.world_bounds.extend(t.v2);
    flat.targets.insert(flat.targets.end(), {t.v0, (t.v0 + t.v1) * 0.5f, (t.v0 + t.v1 + t.v2) / 3.0f});
  }
  const std::size_t stride = std::max<std::size_t>(1, (faithful.size() + kAimedRays - 1) / kAimedRays);
  for (std::size_t i = 0; i < faithful.size(); i += stride) {
    const FlatTriangle& t = *faithful[i];
    flat.centroids.push_back((t.v0 + t.v1 + t.v2) / 3.0f);
    flat.normals.push_back(cross(t.v1 - t.v0, t.v2 - t.v0));
  }
  return flat;
}

// The rounding bound of the oracle (see the top of the file), in world units.
double rounding_bound(const Placement& p, const Ray& ray, double t) {
  const double o = max_abs(ray.org), d = max_abs(ray.dir);
  return 0x1p-16 * (p.cond * (o + p.b_norm + std::fabs(t) * d) + p.a_norm * p.v_norm + p.w_norm) + 0x1p-120;
}

struct Judged {
  bool robust = false;
  double slack = 0;  // in units of t
};

Judged judge(const Flat& flat, const Owner& owner, const Hit& hit, const Ray& ray) {
  Judged out;
  const auto found = flat.triangles.find(owner);
  if (found == flat.triangles.end()) return out;
  const FlatTriangle& t = found->second;
  const Placement& placement = flat.placements[t.placement];
  const double a[3] = {t.v0.x, t.v0.y, t.v0.z}, b[3] = {t.v1.x, t.v1.y, t.v1.z}, c[3] = {t.v2.x, t.v2.y, t.v2.z};
  const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double e3[3] = {c[0] - b[0], c[1] - b[1], c[2] - b[2]};
  const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
  const double d[3] = {ray.dir.x, ray.dir.y, ray.dir.z};
  auto len = [](const double* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); };
  const double area2 = len(n), d_len = len(d);
  if (!(area2 > 0) || !(d_len > 0) || !std::isfinite(area2) || !std::isfinite(d_len)) return out;
  const double cosine = std::fabs(n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) / (area2 * d_len);
  const double delta = rounding_bound(placement, ray, hit.t);
  out.slack = 4 * delta / (std::max(cosine, 0x1p-12) * d_len) + 0x1p-16 * std::fabs(double(hit.t));
  if (!placement.faithful || !(cosine >= 0x1p-12)) return out;
  // Distances to the edges: each barycentric weight times its altitude.
  const double w[3] = {1.0 - double(hit.u) - double(hit.v), hit.u, hit.v};
  const double opposite[3] = {len(e3), len(e2), len(e1)};
  double edge_distance = kInf;
  for (int i = 0; i < 3; ++i) edge_distance = std::min(edge_distance, w[i] * area2 / opposite[i]);
  const double t_hit = hit.t;
  out.robust = edge_distance >= 4 * delta / cosine && t_hit - out.slack >= double(ray.tmin) &&
               t_hit + out.slack <= double(ray.tmax) && std::isfinite(out.slack);
  return out;
}

struct Query {
  Ray ray;
  std::uint32_t mask;
};

struct Answers {
  std::vector<Hit> hits, batch_hits;
  std::vector<std::uint8_t> occluded, batch_occluded;
};

Answers trace(const Scene& scene, const std::vector<Query>& queries) {
  Answers out;
  std::vector<Ray> rays;
  std::vector<std::uint32_t> masks;
  for (const Query& q : queries) {
    out.hits.push_back(scene.intersect(q.ray, q.mask));
    out.occluded.push_back(scene.occluded(q.ray, q.mask) ? 1 : 0);
    rays.push_back(q.ray);
    masks.push_back(q.mask);
  }
  out.batch_hits.resize(rays.size());
  out.batch_occluded.resize(rays.size());
  scene.intersect(rays, out.batch_hits, masks);
  scene.occluded(rays, out.batch_occluded, masks);
  return out;
}

bool same_answers(const Answers& a, const Answers& b) {
  if (a.hits.size() != b.hits.size()) return false;
  for (std::size_t i = 0; i < a.hits.size(); ++i)
    if (!same_bits(a.hits[i], b.hits[i]) || !same_bits(a.batch_hits[i], b.batch_hits[i]) ||
        a.occluded[i] != b.occluded[i] || a.batch_occluded[i] != b.batch_occluded[i])
      return false;
  return true;
}

float decode_t(int selector, ByteReader& in, bool is_tmax) {
  static constexpr std::array<float, 7> kTmin = {0.0f, 0.0f, 1e-4f, -kInf, -1.0f, kNaN, 0.5f};
  static constexpr std::array<float, 7> kTmax = {kInf, kInf, 1.0f, kMax, 0.0f, kNaN, 1e-4f};
  if (selector == 7) return in.f32();
  return (is_tmax ? kTmax : kTmin)[static_cast<std::size_t>(selector)];
}

// The rays of a check: kFuzzedRays from the input (u8 mode: bits 0-1 aimed
// at a target (u8) from a lattice origin, free (origin and direction
// lattice), from a target toward a lattice point, axis-aligned; bits 2-4
// tmin, bits 5-7 tmax; u8 mask selector), then one ray per chosen centroid
// coming in along its normal from outside the scene's box, alternately from
// either side.
std::vector<Query> make_queries(ByteReader& in, const Flat& flat) {
  std::vector<Query> queries;
  auto aim = [&](std::uint8_t k) { return flat.targets.empty() ? Vec3f{} : flat.targets[k % flat.targets.size()]; };
  for (std::size_t i = 0; i < kFuzzedRays; ++i) {
    const std::uint8_t mode = in.u8();
    Ray ray;
    switch (mode & 3) {
      case 0:
        ray.org = in.lattice_vec();
        ray.dir = aim(in.u8()) - ray.org;
        break;
      case 1:
        ray.org = in.lattice_vec();
        ray.dir = in.lattice_vec();
        break;
      case 2:
        ray.org = aim(in.u8());
        ray.dir = in.plain_vec() - ray.org;
        break;
      default: {
        ray.org = in.lattice_vec();
        const std::uint8_t axis = in.u8();
        ray.dir = Vec3f{(axis & 8) ? -0.0f : 0.0f};
        ray.dir[axis % 3] = (axis & 4) ? -1.0f : 1.0f;
        break;
      }
    }
    ray.tmin = decode_t((mode >> 2) & 7, in, false);
    ray.tmax = decode_t((mode >> 5) & 7, in, true);
    queries.push_back({ray, kRayMasks[in.u8() % kRayMasks.size()]});
  }
  const double radius = flat.world_bounds.is_empty() ? 1.0 : 2.0 * max_abs(flat.world_bounds.extent()) + 1.0;
  for (std::size_t i = 0; i < flat.centroids.size(); ++i) {
    const Vec3f n = flat.normals[i];
    const double n_len = std::sqrt(double(n.x) * n.x + double(n.y) * n.y + double(n.z) * n.z);
    if (!(n_len > 0) || !std::isfinite(n_len)) continue;
    const double side = (i % 2 == 0) ? 1.0 : -1.0;
    const Vec3f p = flat.centroids[i];
    Ray ray;
    ray.org = {static_cast<float>(p.x + side * n.x / n_len * radius), static_cast<float>(p.y + side * n.y / n_len * radius),
               static_cast<float>(p.z + side * n.z / n_len * radius)};
    ray.dir = p - ray.org;
    if (!is_finite(ray.org) || !is_finite(ray.dir)) continue;
    queries.push_back({ray, kRayMasks[i % kRayMasks.size()]});
  }
  return queries;
}

// Checks a scene's answers to `queries` against the flat mesh.
void check_against_model(const std::string& label, const Flat& flat, const std::vector<Query>& queries,
                         const Answers& answers) {
  std::size_t scene_hits = 0, naive_hits = 0, same = 0, robust = 0;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const Ray& ray = queries[i].ray;
    const std::uint32_t mask = queries[i].mask;
    const Hit& hit = answers.hits[i];
    auto fail = [&](const std::string& what, const Hit* expected = nullptr) {
      finding(label + ": ray " + std::to_string(i) + " (" + describe(ray) + ", mask " +
              std::to_string(mask) + "): " + what + "; scene: " + describe(hit) +
              (expected ? "; flat naive: " + describe(*expected) : std::string()));
    };
    if (!same_bits(hit, answers.batch_hits[i])) fail("batch intersect gives " + describe(answers.batch_hits[i]));
    if (answers.occluded[i] != answers.batch_occluded[i]) fail("batch occluded differs from single");
    if (hit.is_hit() != (answers.occluded[i] != 0))
      fail(std::string("occluded ") + (answers.occluded[i] ? "true" : "false") + " but intersect " +
           (hit.is_hit() ? "hit" : "missed"));
    const Owner hit_owner{hit.inst, hit.geom, hit.prim};
    if (hit.is_hit()) {
      if (flat.masks.count(hit_owner) == 0) fail("a hit on no valid committed triangle");
      if (!flat.visible(hit_owner, mask)) fail("a hit on a masked-out triangle");
      if (!(hit.t >= ray.tmin && hit.t <= ray.tmax)) fail("a hit outside [tmin, tmax]");
      if (!(hit.u >= 0 && hit.v >= 0 && hit.u <= 1.0f + 1e-6f && hit.v <= 1.0f + 1e-6f &&
            double(hit.u) + hit.v <= 1.0 + 1e-5))
        fail("barycentric weights outside the triangle");
    }
    const Flat::Masked* reference = nullptr;
    for (const Flat::Masked& m : flat.masked)
      if (m.ray_mask == mask) reference = &m;
    Hit expected;
    reference->naive->intersect({&ray, 1}, {&expected, 1});
    Owner expected_owner{kInvalidId, kInvalidId, kInvalidId};
    if (expected.is_hit()) expected_owner = reference->owner[expected.prim];
    Hit expected_named = expected;
    if (expected.is_hit()) {
      expected_named.inst = expected_owner.inst;
      expected_named.geom = expected_owner.geom;
      expected_named.prim = expected_owner.prim;
    }
    scene_hits += hit.is_hit();
    naive_hits += expected.is_hit();
    if (!hit.is_hit() && !expected.is_hit()) continue;
    const Judged scene_judged = hit.is_hit() ? judge(flat, hit_owner, hit, ray) : Judged{};
    const Judged naive_judged = expected.is_hit() ? judge(flat, expected_owner, expected_named, ray) : Judged{};
    robust += naive_judged.robust;
    if (hit.is_hit() && expected.is_hit() && !(hit_owner < expected_owner) && !(expected_owner < hit_owner)) {
      ++same;
      continue;
    }
    if (hit.is_hit() && expected.is_hit()) {
      const double slack = std::max(scene_judged.slack, naive_judged.slack);
      if (std::fabs(double(hit.t) - double(expected.t)) <= slack) continue;
      const bool scene_nearer = hit.t < expected.t;
      if (scene_nearer && scene_judged.robust) fail("the flat mesh misses the scene's nearer robust hit", &expected_named);
      if (!scene_nearer && naive_judged.robust) fail("the scene misses a nearer robust hit", &expected_named);
    } else if (hit.is_hit()) {
      if (scene_judged.robust) fail("a robust hit the flat mesh does not have", &expected_named);
    } else if (naive_judged.robust) {
      fail("the scene misses a robust hit", &expected_named);
    }
  }
  if (show())
    std::fprintf(stderr, "check %s: %zu rays, %zu flat triangles, scene hits %zu, flat naive hits %zu (%zu robust), "
                 "%zu on the same triangle\n", label.c_str(), queries.size(), flat.triangles.size(), scene_hits,
                 naive_hits, robust, same);
}

// ---------------------------------------------------------------------------
// The harness: the scenes, their models and the operations.

struct Harness {
  SceneOptions options;
  std::array<SceneModel, 2> children;  // kinds 0 and 1
  std::shared_ptr<Scene> nested, never_committed, empty;
  SceneModel top;
  std::vector<InstanceModel> instances;
  std::optional<TopCommit> top_commit;
  std::optional<Flat> top_flat;      // of top_commit
  std::uint32_t next_user_id = 1000;

  explicit Harness(const SceneOptions& scene_options) : options(scene_options) {
    for (SceneModel& child : children) child.scene = std::make_shared<Scene>(options);
    top.scene = std::make_shared<Scene>(options);
    auto leaf = std::make_shared<Scene>(options);
    TriangleMesh one;
    one.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    one.indices = {{0, 1, 2}};
    leaf->add_mesh(one);
    leaf->commit();
    nested = std::make_shared<Scene>(options);
    nested->add_instance(leaf, Transform3x4::identity());
    nested->commit();
    never_committed = std::make_shared<Scene>(options);
    never_committed->add_mesh(one);
    empty = std::make_shared<Scene>(options);
    empty->commit();
  }

  SceneModel& scene_model(std::uint8_t selector) { return selector % 3 == 2 ? top : children[selector % 3]; }
  const char* scene_name(const SceneModel& model) const {
    return &model == &top ? "top" : &model == &children[0] ? "child 0" : "child 1";
  }

  std::shared_ptr<const Scene> child_scene(int kind) const {
    switch (kind) {
      case 0:
      case 1: return children[kind].scene;
      case 2: return nested;
      case 3: return never_committed;
      default: return empty;
    }
  }

  // The commit of the top scene must fail exactly when an enabled instance
  // names a scene that was never committed, holds instances or is empty (no
  // valid triangle in its enabled meshes).
  enum class Outcome { succeeds, fails, fails_as_empty };
  Outcome top_commit_outcome() const {
    Outcome outcome = Outcome::succeeds;
    for (const InstanceModel& instance : instances) {
      if (instance.removed || !instance.enabled) continue;
      const auto& committed = instance.child < 2 ? children[instance.child].committed : std::nullopt;
      if (instance.child >= 2 || !committed) return Outcome::fails;
      if (!has_valid_triangle(*committed)) outcome = Outcome::fails_as_empty;
    }
    return outcome;
  }

  // u8 scene (% 3: child 0, child 1, top), u8 vertices (3 + % 14), u8
  // triangles (1 + % 24), u8 bit 0: a view of the harness's arrays (else an
  // owned copy); the vertices (3 lattice values each) and the triangles (3
  // index bytes each: 0xFF -> 0xFFFFFFFF, 0xFE -> one past the last vertex,
  // else byte % vertices).
  void add_mesh(ByteReader& in) {
    SceneModel& model = scene_model(in.u8());
    const std::size_t vertex_count = 3 + in.u8() % (kMaxVertices - 2);
    const std::size_t triangle_count = 1 + in.u8() % kMaxTriangles;
    const bool view = in.u8() & 1;
    if (model.meshes.size() >= kMaxMeshesPerScene) return;
    auto mesh = std::make_unique<MeshModel>();
    mesh->view = view;
    for (std::size_t i = 0; i < vertex_count; ++i) mesh->positions.push_back(in.lattice_vec());
    mesh->rest = mesh->positions;
    for (std::size_t i = 0; i < triangle_count; ++i) {
      std::array<std::uint32_t, 3> tri{};
      for (std::uint32_t& index : tri) {
        const std::uint8_t b = in.u8();
        index = b == 0xFF ? 0xFFFFFFFFu : b == 0xFE ? static_cast<std::uint32_t>(vertex_count) : b % vertex_count;
      }
      mesh->indices.push_back(tri);
    }
    if (view) {
      mesh->view_vertices.assign(4 * vertex_count, 0.0f);
      for (std::size_t i = 0; i < vertex_count; ++i) {
        mesh->view_vertices[4 * i] = mesh->positions[i].x;
        mesh->view_vertices[4 * i + 1] = mesh->positions[i].y;
        mesh->view_vertices[4 * i + 2] = mesh->positions[i].z;
        mesh->view_vertices[4 * i + 3] = kNaN;  // padding the scene must not read
      }
      for (const auto& tri : mesh->indices) mesh->view_indices.insert(mesh->view_indices.end(), {tri[0], tri[1], tri[2], 0xDEADBEEFu});
      MeshView v;
      v.vertices = mesh->view_vertices.data();
      v.vertex_count = vertex_count;
      v.vertex_stride = 4 * sizeof(float);
      v.indices = mesh->view_indices.data();
      v.triangle_count = triangle_count;
      v.index_stride = 4 * sizeof(std::uint32_t);
      mesh->id = model.scene->add_mesh(v);
    } else {
      TriangleMesh owned;
      owned.positions = mesh->positions;
      owned.indices = mesh->indices;
      mesh->id = model.scene->add_mesh(std::move(owned));
    }
    if (show()) std::fprintf(stderr, "add %s mesh %u to %s: %zu vertices, %zu triangles\n", view ? "view" : "owned",
                             mesh->id, scene_name(model), vertex_count, triangle_count);
    model.meshes.push_back(std::move(mesh));
  }

  MeshModel* pick_mesh(SceneModel& model, std::uint8_t b) {
    if (model.meshes.empty()) return nullptr;
    return model.meshes[b % model.meshes.size()].get();
  }

  // u8 scene, u8 mesh, u8 how: 0 move all by a lattice vector, 1 one vertex
  // to a lattice point (NaN and infinities included), 2 scale all, 3 an
  // update of the wrong size (must throw, change nothing), 4 one vertex to
  // NaN, 5 back to where they were added.
  void move_vertices(ByteReader& in) {
    SceneModel& model = scene_model(in.u8());
    MeshModel* mesh = pick_mesh(model, in.u8());
    const std::uint8_t how = in.u8() % 6;
    if (mesh == nullptr) return;
    std::vector<Vec3f> moved = mesh->current();
    switch (how) {
      case 0: {
        const Vec3f by = in.plain_vec();
        for (Vec3f& p : moved) p += by;
        break;
      }
      case 1: moved[in.u8() % moved.size()] = in.lattice_vec(); break;
      case 2: {
        const float s = static_cast<float>(scale_value(in.u8()));
        for (Vec3f& p : moved) p *= s;
        break;
      }
      case 3:
        if (!mesh->view) {
          std::vector<Vec3f> wrong(moved.size() + 1);
          bool threw = false;
          try {
            model.scene->update_vertices(mesh->id, wrong);
          } catch (const SceneError&) {
            threw = true;
          }
          if (!threw) finding("update_vertices of the wrong size did not throw");
        }
        return;
      case 4: moved[in.u8() % moved.size()] = Vec3f{kNaN, 0, 0}; break;
      default: moved = mesh->rest; break;
    }
    if (mesh->removed) {
      bool threw = false;
      try {
        if (mesh->view) model.scene->vertices_changed(mesh->id);
        else model.scene->update_vertices(mesh->id, moved);
      } catch (const SceneError&) {
        threw = true;
      }
      if (!threw) finding("an update of a removed mesh did not throw");
      return;
    }
    const std::vector<Vec3f> previous = mesh->positions;
    mesh->set(moved);
    if (mesh->view) {
      model.scene->vertices_changed(mesh->id);
    } else {
      try {
        model.scene->update_vertices(mesh->id, moved);
        mesh->pending = true;
      } catch (const SceneError& error) {
        if (strict()) finding(std::string("update_vertices of the right size threw: ") + error.what());
        mesh->positions = previous;  // known finding 1: the scene keeps its last commit of this mesh
        if (show()) std::fprintf(stderr, "move vertices of mesh %u in %s: threw (known)\n", mesh->id, scene_name(model));
        return;
      }
    }
    if (show()) std::fprintf(stderr, "move vertices of mesh %u in %s (%d)\n", mesh->id, scene_name(model), how);
  }

  // Whether the scene accepted `t`, checked against what it must do.
  bool accepted(bool threw, const Transform3x4& t, const char* what) {
    const bool must_refuse = !all_finite(t) || determinant(affine_of(t).a) == 0;
    if (must_refuse && !threw) finding(std::string(what) + " accepted " + describe(t));
    if (show()) std::fprintf(stderr, "%s %s: %s\n", what, describe(t).c_str(), threw ? "refused" : "accepted");
    return !threw;
  }

  // u8 child: % 8 below 7 is child (% 8) % 2, 7 one of the scenes the top
  // scene cannot instance (2 + (u8 >> 3) % 3); the transform; u8 mask.
  void add_instance(ByteReader& in) {
    const std::uint8_t child = in.u8();
    const int kind = child % 8 < 7 ? (child % 8) % 2 : 2 + (child >> 3) % 3;
    const Transform3x4 t = decode_transform(in);
    const std::uint32_t mask = mask_value(in.u8());
    if (instances.size() >= kMaxInstances) return;
    const std::uint32_t user_id = next_user_id++;
    bool threw = false;
    GeometryId id = 0;
    try {
      id = top.scene->add_instance(child_scene(kind), t, mask, user_id);
    } catch (const SceneError&) {
      threw = true;
    }
    if (!accepted(threw, t, "add_instance")) return;
    instances.push_back({id, kind, t, mask, user_id, true, false});
  }

  static std::uint32_t mask_value(std::uint8_t b) {
    static constexpr std::array<std::uint32_t, 6> kMasks = {0xFFFFFFFFu, 0x1u, 0x2u, 0x3u, 0x0u, 0x4u};
    return kMasks[b % kMasks.size()];
  }

  void set_transform(ByteReader& in) {
    const std::uint8_t which = in.u8();
    const Transform3x4 t = decode_transform(in);
    if (instances.empty()) return;
    InstanceModel& instance = instances[which % instances.size()];
    bool threw = false;
    try {
      top.scene->set_transform(instance.id, t);
    } catch (const SceneError&) {
      threw = true;
    }
    if (instance.removed) {
      if (!threw) finding("set_transform of a removed instance did not throw");
      return;
    }
    if (accepted(threw, t, "set_transform")) instance.transform = t;
  }

  // u8 target: bit 0 an instance (else a mesh of scene (target >> 1) % 3),
  // u8 index, u8 what: 0 disable, 1 enable, 2 remove, 3 set mask (u8).
  void toggle(ByteReader& in) {
    const std::uint8_t target = in.u8(), index = in.u8(), what = in.u8() % 4;
    const std::uint32_t mask = mask_value(in.u8());
    bool* enabled = nullptr;
    bool* removed = nullptr;
    std::uint32_t* model_mask = nullptr;
    GeometryId id = 0;
    Scene* scene = nullptr;
    if (target & 1) {
      if (instances.empty()) return;
      InstanceModel& instance = instances[index % instances.size()];
      enabled = &instance.enabled, removed = &instance.removed, model_mask = &instance.mask, id = instance.id;
      scene = top.scene.get();
    } else {
      SceneModel& model = scene_model(target >> 1);
      MeshModel* mesh = pick_mesh(model, index);
      if (mesh == nullptr) return;
      enabled = &mesh->enabled, removed = &mesh->removed, model_mask = &mesh->mask, id = mesh->id;
      scene = model.scene.get();
    }
    bool threw = false;
    try {
      switch (what) {
        case 0: scene->disable(id); break;
        case 1: scene->enable(id); break;
        case 2: scene->remove(id); break;
        default: scene->set_mask(id, mask); break;
      }
    } catch (const SceneError&) {
      threw = true;
    }
    if (threw != *removed) finding("geometry " + std::to_string(id) + (threw ? ": refused" : ": accepted after removal"));
    if (threw) return;
    if (what == 0) *enabled = false;
    if (what == 1) *enabled = true;
    if (what == 2) *removed = true;
    if (what == 3) *model_mask = mask;
    if (show()) std::fprintf(stderr, "geometry %u of %s: %d\n", id, target & 1 ? "top" : "a scene", what);
  }

  // u8 child; the top scene's rays (if it has committed); the child's rays.
  // The top scene is not committed again, so it must answer exactly as
  // before (known finding S2 aside: a refit of a mesh it instances).
  void commit_child(ByteReader& in) {
    SceneModel& model = children[in.u8() % 2];
    const int kind = &model == &children[0] ? 0 : 1;
    std::vector<Query> top_probes;
    std::optional<Answers> top_before;
    if (top_flat) {
      top_probes = make_queries(in, *top_flat);
      top_before = trace(*top.scene, top_probes);
    }
    model.scene->commit();
    model.committed = snapshot(model);
    bool refitted_under_top = false;
    if (model.scene->stats().refits > 0 && top_commit)
      for (const InstanceModel& instance : instances)
        if (instance.child == kind) refitted_under_top = true;
    if (show()) std::fprintf(stderr, "commit child %d: %zu refits, %zu rebuilds, %zu builds\n", kind,
                             model.scene->stats().refits, model.scene->stats().rebuilds, model.scene->stats().builds);
    TopCommit own;
    own.own = *model.committed;
    const Flat flat = flatten(own, options.build.triangle_test);
    const std::vector<Query> queries = make_queries(in, flat);
    check_against_model(kind == 0 ? "child 0" : "child 1", flat, queries, trace(*model.scene, queries));
    if (!top_before) return;
    if (!refitted_under_top) {
      if (!same_answers(*top_before, trace(*top.scene, top_probes)))
        finding("a child's commit without refits changed the answers of the top scene");
    } else if (strict()) {
      check_against_model("top (a child refitted since its commit)", *top_flat, top_probes, trace(*top.scene, top_probes));
    }
  }

  TopCommit model_top_commit() const {
    TopCommit commit;
    commit.own = snapshot(top);
    for (const InstanceModel& instance : instances) {
      if (instance.removed || !instance.enabled) continue;
      commit.instances.push_back({instance.user_id, instance.mask, instance.transform, *children[instance.child].committed});
    }
    return commit;
  }

  void commit_top(ByteReader& in) {
    const Outcome outcome = top_commit_outcome();
    bool must_fail = outcome != Outcome::succeeds;
    // The answers before, on rays made for the last commit's flat mesh.
    std::vector<Query> probes;
    std::optional<Answers> before;
    if (top_flat) {
      probes = make_queries(in, *top_flat);
      before = trace(*top.scene, probes);
    }
    bool threw = false;
    std::string message;
    try {
      top.scene->commit();
    } catch (const SceneError& error) {
      threw = true;
      message = error.what();
    }
    if (show()) std::fprintf(stderr, "commit top: %s%s\n", threw ? "failed: " : "ok", message.c_str());
    // Known finding 3: a child whose meshes lost their last valid triangle
    // two commits ago passes for not empty.
    if (outcome == Outcome::fails_as_empty && !threw && !strict()) must_fail = false;
    if (threw != must_fail)
      finding(std::string("the top commit ") + (threw ? "failed (" + message + ")" : "succeeded") + ", the model says " +
              (must_fail ? "it must fail" : "it must succeed"));
    if (threw) {
      if (top.scene->committed() != top_commit.has_value()) finding("a failed commit changed committed()");
      if (before && !same_answers(*before, trace(*top.scene, probes))) finding("a failed commit changed the answers");
      if (!strict())
        for (const auto& mesh : top.meshes)
          if (mesh->pending && mesh->enabled && !mesh->removed) mesh->uncertain = true;
      return;
    }
    for (const auto& mesh : top.meshes)
      if (mesh->enabled) mesh->pending = false;
    top_commit = model_top_commit();
    top_flat.emplace(flatten(*top_commit, options.build.triangle_test));
    const std::vector<Query> queries = make_queries(in, *top_flat);
    check_against_model("top", *top_flat, queries, trace(*top.scene, queries));
  }
};

// u8: bits 0-2 the bottom-level accelerator, bits 3-4 the rebuild policy,
// bit 5 Moller-Trumbore, bit 6 the portable wide kernel.
SceneOptions decode_options(std::uint8_t b) {
  static const std::array<const char*, 8> kAccels = {"bvh8",     "bvh4",     "bvh-sah", "bvh-median",
                                                     "bvh-sweep", "bvh-sbvh", "grid",    "naive"};
  SceneOptions options;
  options.build.accel = kAccels[b & 7];
  options.build.threads = 1;
  switch ((b >> 3) & 3) {
    case 0: break;
    case 1: options.rebuild.mode = RebuildPolicy::Mode::always_refit; break;
    case 2: options.rebuild.mode = RebuildPolicy::Mode::always_rebuild; break;
    default: options.rebuild.max_sah_growth = 1.0; break;
  }
  options.build.triangle_test = (b & 32) ? TriangleTest::moller_trumbore : TriangleTest::watertight;
  if (b & 64) options.build.wide_isa = "portable";
  return options;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  const SceneOptions options = decode_options(in.u8());
  if (show()) std::fprintf(stderr, "scene options: %s, rebuild %d\n", options.build.accel.c_str(),
                           static_cast<int>(options.rebuild.mode));
  Harness harness(options);
  // u8 op % 8: 0-1 add a mesh, 2 move vertices, 3 add an instance, 4 set a
  // transform, 5 disable/enable/remove/mask, 6 commit a child scene, 7
  // commit the top scene. At the end: both children and the top commit.
  for (std::size_t op = 0; op < kMaxOps && !in.at_end(); ++op) {
    switch (in.u8() % 8) {
      case 0:
      case 1: harness.add_mesh(in); break;
      case 2: harness.move_vertices(in); break;
      case 3: harness.add_instance(in); break;
      case 4: harness.set_transform(in); break;
      case 5: harness.toggle(in); break;
      case 6: harness.commit_child(in); break;
      default: harness.commit_top(in); break;
    }
  }
  static const std::uint8_t kZero = 0;
  ByteReader zeros(&kZero, 0);
  for (std::uint8_t child = 0; child < 2; ++child) {
    const std::uint8_t selector[1] = {child};
    ByteReader pick(selector, 1);
    harness.commit_child(pick);
  }
  harness.commit_top(zeros);
  return 0;
}
