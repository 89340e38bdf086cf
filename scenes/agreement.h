#pragma once
/// Per-ray agreement of a tracer with Embree: hit/miss, triangle id, and t within
/// T_REL_TOL * max(1, |t|) where the ids agree. Where the ids differ but both t agree, the ray
/// still agrees when our triangle is one of Embree's own hits at that t (a tie: coplanar
/// overlapping triangles, or a shared edge both contain); such rays are counted apart.
/// Disagreements are classified by cause.

#include "scenes/embree_tracer.h"
#include "scenes/ray.h"
#include "scenes/scene.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace scene {

struct Disagreement {
  uint32_t ray;
  Hit ours, reference;
  std::string cause;
};

class Agreement {
public:
  static constexpr double T_REL_TOL = 1e-4;
  /// Barycentric distance from an edge under which a hit counts as an edge/vertex hit.
  static constexpr double EDGE_EPS = 1e-3;

  Agreement(std::string name, const std::vector<Triangle>& tris)
      : m_name(std::move(name)), m_tris(tris) {}

  /// `embree` (optional) answers the tie query.
  void compare(uint32_t ray_index, const Ray& ray, const Hit& ours, const Hit& reference,
               const EmbreeTracer* embree);

  uint64_t rays() const { return m_rays; }
  uint64_t agreed() const { return m_agreed; }
  /// Rays that agree only through a tie (included in agreed()).
  uint64_t ties() const { return m_ties; }
  double fraction() const {
    return m_rays ? static_cast<double>(m_agreed) / static_cast<double>(m_rays) : 1.0;
  }
  const std::map<std::string, uint64_t>& causes() const { return m_causes; }
  const std::vector<Disagreement>& examples() const { return m_examples; }
  const std::string& name() const { return m_name; }
  nlohmann::json to_json() const;

private:
  /// Smallest barycentric coordinate of the point o + t d in triangle `tri` (negative outside).
  double edge_distance(uint32_t tri, const Ray& ray, double t) const;
  std::string classify(const Ray& ray, const Hit& ours, const Hit& reference) const;

  std::string m_name;
  const std::vector<Triangle>& m_tris;
  uint64_t m_rays = 0, m_agreed = 0, m_ties = 0;
  std::map<std::string, uint64_t> m_causes;
  std::vector<Disagreement> m_examples;
};

} // namespace scene
