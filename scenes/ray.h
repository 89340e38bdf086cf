#pragma once
/// A ray and a hit as the reference tracers and the firmware see them.

#include <cstdint>

namespace scene {

struct Ray {
  float o[3];
  float d[3]; ///< not normalised: t is in units of |d|
};

struct Hit {
  static constexpr uint32_t NONE = 0xFFFFFFFFu;
  float t = 0.0f;
  uint32_t tri = NONE;
  bool hit() const { return tri != NONE; }
};

} // namespace scene
