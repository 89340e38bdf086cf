#include "scenes/grug_tracer.h"

#include <cmath>
#include <limits>

namespace scene {

uint32_t GrugTracer::cell_index(float x, uint32_t grid) {
  // (x + 1) * N / 2 is exact in double for every float x in [-1, 1] and N <= 512.
  const double v = std::floor((static_cast<double>(x) + 1.0) * (0.5 * grid));
  if (!(v >= 0.0))
    return 0;
  if (v >= static_cast<double>(grid))
    return grid - 1;
  return static_cast<uint32_t>(v);
}

float GrugTracer::exit_t(const GrugGroup& g, const Ray& ray, const float inv_d[3]) {
  float t = std::numeric_limits<float>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (ray.d[k] == 0.0f)
      continue;
    const float plane = ray.d[k] > 0.0f ? g.hi[k] : g.lo[k];
    const float tk = (plane - ray.o[k]) * inv_d[k];
    if (tk < t)
      t = tk;
  }
  return t;
}

Hit GrugTracer::trace(const Ray& ray, TraceCounters& c) const {
  Hit hit;
  float inv_d[3];
  KdTracer::inverse(ray, inv_d);
  const float lo[3] = {-1.0f, -1.0f, -1.0f}, hi[3] = {1.0f, 1.0f, 1.0f};
  float t_enter, t_abs_max;
  if (!KdTracer::clip_box(ray, inv_d, lo, hi, t_enter, t_abs_max))
    return hit;
  float t_min = t_enter; // clip_box starts at 0: max(enter, 0)
  // Every iteration leaves a group through a face; a ray crosses at most 3 * grid faces.
  uint32_t budget = 3 * m_g.grid + 8;
  while (t_min < t_abs_max && budget-- > 0) {
    float t_hash = t_min;
    const GrugGroup* group = nullptr;
    float t_max = t_min;
    for (int attempt = 0; attempt <= NUDGE_TRIES; ++attempt) {
      float p[3];
      uint32_t cell[3];
      for (int k = 0; k < 3; ++k) {
        p[k] = ray.o[k] + t_hash * ray.d[k];
        cell[k] = cell_index(p[k], m_g.grid);
      }
      group = &m_g.groups[m_g.entry(m_g.cell_id(cell[0], cell[1], cell[2]))];
      t_max = exit_t(*group, ray, inv_d);
      if (t_max > t_min)
        break;
      t_hash = t_min + (t_min + 1.0f) * (NUDGE * static_cast<float>(1u << attempt));
    }
    ++c.groups;
    if (!(t_max > t_min)) { // no group ahead found: skip the nudged interval
      t_min = t_hash;
      continue;
    }
    if (t_max > t_abs_max)
      t_max = t_abs_max;
    if (group->tri_count > 0 &&
        m_kd.traverse(group->root, ray, inv_d, t_min, t_max, t_min, t_max, hit, c))
      return hit;
    t_min = t_max;
  }
  return hit;
}

} // namespace scene
