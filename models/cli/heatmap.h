#pragma once
/// Per-pixel heatmaps of the kernels' work counts (down-traversal steps, triangle tests, GrUG
/// groups) as RGBA8 images for write_png.

#include <cstdint>
#include <vector>

namespace cli {

/// One RGBA8 pixel (0xAABBGGRR) per value: 0 to `max` through the viridis colour map (dark
/// violet to yellow), above `max` yellow; a NaN value (a pixel that was not traced) black.
std::vector<uint32_t> heatmap(const std::vector<float>& values, float max);

} // namespace cli
