#include "scenes/agreement.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace scene {

namespace {

glm::dvec3 at(const Ray& r, double t) {
  return glm::dvec3(r.o[0] + t * r.d[0], r.o[1] + t * r.d[1], r.o[2] + t * r.d[2]);
}

/// The same three vertices, in any order: the same triangle (SceneCompiler's duplicates).
bool same_vertices(const Triangle& a, const Triangle& b) {
  return std::is_permutation(a.begin(), a.end(), b.begin());
}

} // namespace

double Agreement::edge_distance(uint32_t tri, const Ray& ray, double t) const {
  const Triangle& tr = m_tris[tri];
  const glm::dvec3 a(tr[0]), b(tr[1]), c(tr[2]);
  const glm::dvec3 p = at(ray, t);
  const glm::dvec3 n = glm::cross(b - a, c - a);
  const double nn = glm::dot(n, n);
  if (!(nn > 0.0))
    return -1.0;
  const double wa = glm::dot(glm::cross(c - b, p - b), n) / nn;
  const double wb = glm::dot(glm::cross(a - c, p - c), n) / nn;
  const double wc = 1.0 - wa - wb;
  return std::min({wa, wb, wc});
}

std::string Agreement::classify(const Ray& ray, const Hit& ours, const Hit& ref) const {
  if (ours.hit() && ref.hit() && ours.tri == ref.tri)
    return "t beyond tolerance";
  if (ours.hit() && ref.hit()) {
    const double dt = std::fabs(static_cast<double>(ours.t) - ref.t);
    const double tol = T_REL_TOL * std::max(1.0, std::fabs(static_cast<double>(ref.t)));
    const glm::dvec3 na =
        glm::normalize(glm::cross(glm::dvec3(m_tris[ours.tri][1] - m_tris[ours.tri][0]),
                                  glm::dvec3(m_tris[ours.tri][2] - m_tris[ours.tri][0])));
    const glm::dvec3 nb =
        glm::normalize(glm::cross(glm::dvec3(m_tris[ref.tri][1] - m_tris[ref.tri][0]),
                                  glm::dvec3(m_tris[ref.tri][2] - m_tris[ref.tri][0])));
    if (dt <= tol && std::fabs(glm::dot(na, nb)) > 1.0 - 1e-6 &&
        edge_distance(ours.tri, ray, ours.t) > EDGE_EPS &&
        edge_distance(ref.tri, ray, ref.t) > EDGE_EPS)
      return "t tie (coplanar overlapping triangles)";
    if (std::fabs(edge_distance(ours.tri, ray, ours.t)) <= EDGE_EPS ||
        std::fabs(edge_distance(ref.tri, ray, ref.t)) <= EDGE_EPS)
      return dt <= tol ? "edge/vertex (shared edge, same t)"
                       : "edge/vertex (silhouette, different t)";
    return "different triangle";
  }
  const Hit& h = ours.hit() ? ours : ref;
  if (std::fabs(edge_distance(h.tri, ray, h.t)) <= EDGE_EPS)
    return ours.hit() ? "edge graze (only ours hits)" : "edge graze (only Embree hits)";
  return ours.hit() ? "hit where Embree misses" : "miss where Embree hits";
}

void Agreement::compare(uint32_t ray_index, const Ray& ray, const Hit& ours, const Hit& ref,
                        const EmbreeTracer* embree) {
  ++m_rays;
  if (!ours.hit() && !ref.hit()) {
    ++m_agreed;
    return;
  }
  if (ours.hit() && ref.hit()) {
    const double tol = T_REL_TOL * std::max(1.0, std::fabs(static_cast<double>(ref.t)));
    const bool t_same = std::fabs(static_cast<double>(ours.t) - ref.t) <= tol;
    if (t_same && ours.tri == ref.tri) {
      ++m_agreed;
      return;
    }
    // An exact copy of Embree's triangle is hit wherever it is: a tie, without asking Embree
    // for every hit (N coincident copies would make that N hits per ray).
    if (t_same && same_vertices(m_tris[ours.tri], m_tris[ref.tri])) {
      ++m_agreed;
      ++m_ties;
      return;
    }
    if (t_same && embree) {
      for (const Hit& h : embree->all_hits(ray, static_cast<float>(ref.t + tol)))
        if (h.tri == ours.tri && std::fabs(static_cast<double>(h.t) - ref.t) <= tol) {
          ++m_agreed;
          ++m_ties;
          return;
        }
    }
  }
  std::string cause = classify(ray, ours, ref);
  ++m_causes[cause];
  if (m_examples.size() < 20)
    m_examples.push_back({ray_index, ours, ref, cause});
}

nlohmann::json Agreement::to_json() const {
  nlohmann::json j;
  j["rays"] = m_rays;
  j["agreed"] = m_agreed;
  j["agree_fraction"] = fraction();
  j["ties"] = m_ties;
  nlohmann::json c = nlohmann::json::object();
  for (const auto& [k, v] : m_causes)
    c[k] = v;
  j["causes"] = c;
  return j;
}

} // namespace scene
