#pragma once
/// Ground truth: Embree 3 (rtcIntersect1, robust scene) on the normalised triangles.

#include "scenes/ray.h"
#include "scenes/scene.h"

#include <embree3/rtcore.h>

#include <vector>

namespace scene {

class EmbreeTracer {
public:
  explicit EmbreeTracer(const std::vector<Triangle>& tris);
  ~EmbreeTracer();
  EmbreeTracer(const EmbreeTracer&) = delete;
  EmbreeTracer& operator=(const EmbreeTracer&) = delete;

  /// Closest hit with t in [0, inf).
  Hit trace(const Ray& ray) const;
  /// Closest hit with t in [t_min, t_max] (Embree's tnear and tfar): a secondary ray's occluder.
  Hit trace(const Ray& ray, float t_min, float t_max) const;
  /// Every hit with t in [0, t_max], in no particular order (an Embree filter callback
  /// rejects each candidate so that traversal goes on).
  std::vector<Hit> all_hits(const Ray& ray, float t_max) const;

private:
  RTCDevice m_device = nullptr;
  RTCScene m_scene = nullptr;
};

} // namespace scene
