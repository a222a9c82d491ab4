#include "box_bvh.hpp"

#include <algorithm>

namespace rtaccel::embree3 {

std::vector<bvh::Bvh2Node> build_box_bvh(std::span<const Aabb> boxes, std::vector<std::uint32_t>& leaf_order) {
  leaf_order.clear();
  for (std::uint32_t i = 0; i < boxes.size(); ++i)
    if (!boxes[i].is_empty() && is_finite(boxes[i].min) && is_finite(boxes[i].max)) leaf_order.push_back(i);
  std::vector<bvh::Bvh2Node> nodes;
  if (leaf_order.empty()) return nodes;
  nodes.reserve(2 * leaf_order.size());
  nodes.emplace_back();
  struct Pending {
    std::uint32_t node;
    std::size_t begin, end;
  };
  std::vector<Pending> pending{{0, 0, leaf_order.size()}};
  while (!pending.empty()) {
    const Pending task = pending.back();
    pending.pop_back();
    Aabb bounds, centroids;
    for (std::size_t i = task.begin; i < task.end; ++i) {
      bounds.extend(boxes[leaf_order[i]]);
      centroids.extend(boxes[leaf_order[i]].center());
    }
    nodes[task.node].bounds_min = bounds.min;
    nodes[task.node].bounds_max = bounds.max;
    if (task.end - task.begin <= 1) {
      nodes[task.node].first_index = static_cast<std::uint32_t>(task.begin);
      nodes[task.node].triangle_count = static_cast<std::uint32_t>(task.end - task.begin);
      continue;
    }
    const int axis = centroids.largest_axis();
    const std::size_t middle = task.begin + (task.end - task.begin) / 2;
    std::nth_element(leaf_order.begin() + static_cast<std::ptrdiff_t>(task.begin),
                     leaf_order.begin() + static_cast<std::ptrdiff_t>(middle),
                     leaf_order.begin() + static_cast<std::ptrdiff_t>(task.end),
                     [&](std::uint32_t a, std::uint32_t b) { return boxes[a].center()[axis] < boxes[b].center()[axis]; });
    const auto first_child = static_cast<std::uint32_t>(nodes.size());
    nodes[task.node].first_index = first_child;
    nodes[task.node].triangle_count = 0;
    nodes.emplace_back();
    nodes.emplace_back();
    pending.push_back({first_child + 1, middle, task.end});
    pending.push_back({first_child, task.begin, middle});
  }
  return nodes;
}

}  // namespace rtaccel::embree3
