#include "models/cli/heatmap.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace cli {

namespace {

/// Viridis (matplotlib's default colour map) at 9 evenly spaced points, linearly interpolated.
constexpr std::array<std::array<float, 3>, 9> VIRIDIS = {{{0.267f, 0.005f, 0.329f},
                                                          {0.278f, 0.175f, 0.483f},
                                                          {0.230f, 0.322f, 0.546f},
                                                          {0.173f, 0.449f, 0.558f},
                                                          {0.128f, 0.567f, 0.551f},
                                                          {0.153f, 0.683f, 0.502f},
                                                          {0.369f, 0.789f, 0.383f},
                                                          {0.678f, 0.864f, 0.190f},
                                                          {0.993f, 0.906f, 0.144f}}};

uint32_t colour(float x) {
  const float pos = std::clamp(x, 0.0f, 1.0f) * static_cast<float>(VIRIDIS.size() - 1);
  const size_t i = std::min(static_cast<size_t>(pos), VIRIDIS.size() - 2);
  const float f = pos - static_cast<float>(i);
  uint32_t rgba = 0xFF000000u;
  for (int c = 0; c < 3; ++c) {
    const float v = VIRIDIS[i][c] + f * (VIRIDIS[i + 1][c] - VIRIDIS[i][c]);
    rgba |= static_cast<uint32_t>(std::lround(255.0f * v)) << (8 * c);
  }
  return rgba;
}

} // namespace

std::vector<uint32_t> heatmap(const std::vector<float>& values, float max) {
  std::vector<uint32_t> rgba(values.size(), 0xFF000000u);
  const float scale = max > 0.0f ? 1.0f / max : 0.0f;
  for (size_t i = 0; i < values.size(); ++i)
    if (!std::isnan(values[i]))
      rgba[i] = colour(values[i] * scale);
  return rgba;
}

} // namespace cli
