// Pictures of a mesh as an accelerator sees it, or of a scene, from the
// primary rays of rtaccel::gen::generate_rays (one ray per pixel, row 0 at
// the top):
//   shaded  - simple diffuse shading of the geometric normal,
//   depth   - hit distance, near bright and far dark, misses black,
//   heatmap - traversal cost per pixel (boxes or cells visited plus
//             triangles tested), with a colour bar and its scale beneath.
#pragma once

#include <array>
#include <span>
#include <string>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/gen/ray_generators.hpp"
#include "rtaccel/render/image.hpp"

namespace rtaccel::render {

// ---- colour scale -----------------------------------------------------------

// The heat map's colour for t in [0, 1] (clamped; NaN counts as 0): dark
// violet through red and orange to pale yellow, piecewise linear between five
// control colours whose luminance rises strictly, so the luminance of
// heat_colour_linear(t) rises strictly with t and the map reads in grey too.
std::array<double, 3> heat_colour_linear(double t);  // components in [0, 1]
Rgb8 heat_colour(double t);                          // the same, rounded to 8 bits

// Rec. 709 luminance of a linear-scale colour, in [0, 1].
double luminance(const std::array<double, 3>& rgb);

// ---- traversal cost ---------------------------------------------------------

// nodes_visited + triangles_tested.
inline double ray_cost(const RayCost& cost) { return double(cost.nodes_visited) + double(cost.triangles_tested); }

// The value below which `fraction` of the costs lie (nearest rank; 0 for no
// rays). The bench uses the 99th percentile over all accelerators of a scene
// as the top of their common colour scale, so that a few very expensive
// pixels do not wash every picture out.
double cost_percentile(std::span<const RayCost> costs, double fraction);

struct HeatmapOptions {
  double scale_max = 0;  // cost drawn with the top colour (and anything above it); <= 0: the largest cost
  std::string title;     // drawn in the top-left corner when not empty (e.g. the accelerator)
  std::string unit = "nodes + triangles per ray";
};

// Height of the legend strip under a heat map `width` pixels wide.
unsigned heatmap_legend_height(unsigned width);

// A width x (height + heatmap_legend_height(width)) image: the cost of ray
// row * width + col at pixel (col, row), then the legend strip: the colour
// bar from 0 to scale_max with tick labels at 0, half and the top ("N+" when
// costs were clamped there) and the unit.
Image heatmap_image(std::span<const RayCost> costs, unsigned width, unsigned height, const HeatmapOptions& options);

// ---- surfaces ---------------------------------------------------------------

// Diffuse shading: a key light above and to the left, a head light, and a
// dark gradient background for misses. rays and hits have width*height entries.
Image shaded_image(const TriangleMesh& mesh, std::span<const Ray> rays, std::span<const Hit> hits, unsigned width,
                   unsigned height);
// The same for any geometry: `triangle` gives the world-space triangle of a hit.
Image shaded_image(const gen::HitTriangle& triangle, std::span<const Ray> rays, std::span<const Hit> hits,
                   unsigned width, unsigned height);

// Hit distance between the nearest and the farthest hit, as grey levels.
Image depth_image(std::span<const Hit> hits, unsigned width, unsigned height);

// ---- one call ---------------------------------------------------------------

enum class RenderMode { shaded, heatmap, depth };
RenderMode parse_render_mode(const std::string& name);  // throws std::invalid_argument
const char* to_string(RenderMode mode);

// Generates the primary rays for the mesh, traces them with `accel` (built
// over `mesh`) and draws the picture. The heat map's scale is the 99th
// percentile of its own costs, titled with the accelerator's name.
Image render_mesh(const TriangleMesh& mesh, const Accelerator& accel, RenderMode mode, unsigned width,
                  unsigned height);

// The shaded or depth picture of any target (a scene: io::BuiltScene's
// trace_target()), from the primary rays of generate_rays(primary, target).
// render_mesh(mesh, accel, ...) draws those two modes through this. Throws
// std::invalid_argument for heatmap: traversal costs are counted by an
// Accelerator only.
Image render_target(const gen::TraceTarget& target, RenderMode mode, unsigned width, unsigned height);

}  // namespace rtaccel::render
