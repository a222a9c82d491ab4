#include "rtaccel/accelerator.hpp"

#include <chrono>
#include <functional>
#include <memory>
#include <sstream>

#include "bvh/bvh2_accelerator.hpp"
#include "bvh/wide_accelerator.hpp"
#include "grid/grid_accelerator.hpp"
#include "naive/naive_accelerator.hpp"
#include "rtaccel/bvh/binned_sah_builder.hpp"
#include "rtaccel/bvh/median_builder.hpp"
#include "rtaccel/bvh/spatial_split_builder.hpp"
#include "rtaccel/bvh/sweep_sah_builder.hpp"
#include "rtaccel/bvh/traverse.hpp"

namespace rtaccel {

namespace {

using Factory = std::function<std::unique_ptr<Accelerator>(const TriangleMesh&, const BuildOptions&)>;

// kRefittable: whether the builder's leaves hold whole triangles, whose
// boxes a refit can recompute (not spatial splits' clipped references).
template <class Builder, bool kRefittable = true>
Factory bvh2_factory(const char* name) {
  return [name](const TriangleMesh& mesh, const BuildOptions& options) -> std::unique_ptr<Accelerator> {
    const auto start = std::chrono::steady_clock::now();
    bvh::Bvh2 tree = Builder(options).build(mesh);
    const double build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return bvh::make_bvh2_accelerator(name, std::move(tree), mesh, options, build_ms, kRefittable);
  };
}

struct Registration {
  const char* name;
  Factory make;
};

const std::vector<Registration>& registry() {
  static const std::vector<Registration> entries = {
      {"naive", naive::make_naive_accelerator},
      {"bvh-median", bvh2_factory<bvh::ObjectMedianBuilder>("bvh-median")},
      {"bvh-sah", bvh2_factory<bvh::BinnedSahBuilder>("bvh-sah")},
      {"bvh-sweep", bvh2_factory<bvh::SweepSahBuilder>("bvh-sweep")},
      {"bvh-sbvh", bvh2_factory<bvh::SpatialSplitBuilder, false>("bvh-sbvh")},
      {"bvh4", bvh::make_wide_accelerator<4>},
      {"bvh8", bvh::make_wide_accelerator<8>},
      {"bvh8-compact",
       [](const TriangleMesh& mesh, const BuildOptions& options) {
         const std::size_t copy_bytes = mesh.positions.size() * sizeof(Vec3f) +
                                        mesh.indices.size() * sizeof(std::array<std::uint32_t, 3>);
         return bvh::make_compact_wide_accelerator<8>(std::make_shared<const TriangleMesh>(mesh), options,
                                                      copy_bytes);
       }},
      {"grid", grid::make_grid_accelerator},
  };
  return entries;
}

std::string format_number(double value) {
  std::ostringstream text;
  text << value;  // shortest natural form: 4, 0.5, 1e+06
  return text.str();
}

void check_range(const char* option, double value, double low, double high) {
  if (!(value >= low && value <= high))
    throw InvalidOptions(std::string(option) + " must be in [" + format_number(low) + ", " + format_number(high) +
                         "], got " + format_number(value));
}

void validate(const BuildOptions& options) {
  check_range("max_leaf_size", options.max_leaf_size, 1, 1 << 20);
  check_range("sah_max_leaf_size", options.sah_max_leaf_size, 1, 1 << 20);
  check_range("max_depth", options.max_depth, 1, bvh::kTraversalStackSize);
  check_range("sah_bins", options.sah_bins, 2, 64);
  check_range("sah_traversal_cost", options.sah_traversal_cost, 0, 1e6);
  check_range("sah_triangle_cost", options.sah_triangle_cost, 1e-6, 1e6);
  check_range("spatial_split_budget", options.spatial_split_budget, 0, 4);
  check_range("threads", options.threads, 0, 4096);
  check_range("grid_lambda", options.grid_lambda, 1e-3, 1e3);
  check_range("grid_max_cells", double(options.grid_max_cells), 1, double(std::size_t{1} << 30));
}

}  // namespace

const char* to_string(TriangleTest test) {
  return test == TriangleTest::moller_trumbore ? "moller-trumbore" : "watertight";
}

std::vector<std::string> accelerator_names() {
  std::vector<std::string> names;
  for (const Registration& entry : registry()) names.emplace_back(entry.name);
  return names;
}

std::vector<std::byte> Accelerator::save() const {
  throw InvalidOptions(stats().accel + " cannot be saved (bvh4 and bvh8 can)");
}

void Accelerator::intersect_filtered(std::span<const Ray>, std::span<Hit>, const HitFilter&) const {
  throw InvalidOptions(stats().accel + " does not support hit filters");
}
void Accelerator::occluded_filtered(std::span<const Ray>, std::span<std::uint8_t>, const HitFilter&) const {
  throw InvalidOptions(stats().accel + " does not support hit filters");
}

std::unique_ptr<Accelerator> make_compact_accelerator(std::shared_ptr<const TriangleMesh> mesh,
                                                      const BuildOptions& options) {
  validate(options);
  if (options.accel == "bvh8" || options.accel == "bvh8-compact")
    return bvh::make_compact_wide_accelerator<8>(std::move(mesh), options, 0);
  throw InvalidOptions("a compact structure is bvh8 (or bvh8-compact), got '" + options.accel + "'");
}

std::unique_ptr<Accelerator> make_accelerator(const TriangleMesh& mesh, const BuildOptions& options) {
  validate(options);
  for (const Registration& entry : registry())
    if (options.accel == entry.name) return entry.make(mesh, options);
  std::string known;
  for (const Registration& entry : registry()) known += (known.empty() ? "" : ", ") + std::string(entry.name);
  throw InvalidOptions("unknown accelerator '" + options.accel + "' (known: " + known + ")");
}

}  // namespace rtaccel
