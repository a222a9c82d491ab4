#include "rtaccel/saved_structure.hpp"

#include "bvh/wide_accelerator.hpp"
#include "bvh/wide_serialize.hpp"

namespace rtaccel {

std::vector<std::byte> save_structure(const Accelerator& accel) { return accel.save(); }

std::unique_ptr<Accelerator> load_structure(std::span<const std::byte> bytes, const BuildOptions& options) {
  if (bvh::saved_wide_width(bytes) == 4) return bvh::load_wide_accelerator<4>(bytes, options);
  return bvh::load_wide_accelerator<8>(bytes, options);
}

}  // namespace rtaccel
