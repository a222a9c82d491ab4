// The Embree-free half of embree_tracer.hpp: the query forms' names and the
// Accelerator view of an EmbreeScene (one form, one thread count).
#include <stdexcept>
#include <utility>

#include "bench/embree_tracer.hpp"

namespace rtaccel::bench {
namespace {

class EmbreeAccelerator final : public Accelerator {
 public:
  EmbreeAccelerator(std::shared_ptr<const EmbreeScene> scene, EmbreeQuery query, unsigned threads)
      : scene_(std::move(scene)), query_(query), threads_(threads) {}

  void intersect(std::span<const Ray> rays, std::span<Hit> hits) const override {
    scene_->intersect(query_, threads_, rays, hits);
  }
  void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override {
    scene_->occluded(query_, threads_, rays, occluded);
  }
  AccelStats stats() const override { return scene_->stats(); }
  void intersect_counting(std::span<const Ray>, std::span<Hit>, std::span<RayCost>) const override {
    throw std::logic_error("embree: per-ray traversal counts are not available");
  }

 private:
  std::shared_ptr<const EmbreeScene> scene_;
  EmbreeQuery query_;
  unsigned threads_;
};

}  // namespace

const std::vector<EmbreeQuery>& all_embree_queries() {
  static const std::vector<EmbreeQuery> queries = {EmbreeQuery::single, EmbreeQuery::packet8, EmbreeQuery::packet16,
                                                   EmbreeQuery::stream_coherent, EmbreeQuery::stream_incoherent};
  return queries;
}

const char* to_string(EmbreeQuery query) {
  switch (query) {
    case EmbreeQuery::single: return "single";
    case EmbreeQuery::packet8: return "packet8";
    case EmbreeQuery::packet16: return "packet16";
    case EmbreeQuery::stream_coherent: return "stream-coherent";
    case EmbreeQuery::stream_incoherent: return "stream-incoherent";
  }
  return "?";
}

EmbreeQuery parse_embree_query(const std::string& name) {
  for (EmbreeQuery query : all_embree_queries()) {
    if (name == to_string(query)) return query;
  }
  throw std::invalid_argument("unknown Embree query form \"" + name +
                              "\" (expected single, packet8, packet16, stream-coherent or stream-incoherent)");
}

std::unique_ptr<Accelerator> embree_accelerator(std::shared_ptr<const EmbreeScene> scene, EmbreeQuery query,
                                                unsigned threads) {
  if (!scene->supports(query)) {
    throw std::invalid_argument(std::string("embree: the device has no native ") + to_string(query) + " queries");
  }
  return std::make_unique<EmbreeAccelerator>(std::move(scene), query, threads);
}

std::unique_ptr<Accelerator> make_embree_tracer(const TriangleMesh& mesh, const EmbreeOptions& options) {
  return embree_accelerator(make_embree_scene(mesh, options), options.query, options.threads);
}

}  // namespace rtaccel::bench
