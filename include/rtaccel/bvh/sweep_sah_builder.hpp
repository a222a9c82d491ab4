// PLACEHOLDER (being written): builds with BinnedSahBuilder for now.
#pragma once

#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/bvh2.hpp"

namespace rtaccel::bvh {

class SweepSahBuilder {
 public:
  explicit SweepSahBuilder(const BuildOptions& options) : options_(options) {}
  Bvh2 build(const TriangleMesh& mesh) const;

 private:
  BuildOptions options_;
};

}  // namespace rtaccel::bvh
