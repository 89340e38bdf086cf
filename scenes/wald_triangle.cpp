#include "scenes/wald_triangle.h"

#include "firmware/include/wald_intersect.h"

#include <cmath>
#include <cstring>

namespace scene {

GrugWaldTriangle WaldTriangle::make(const Triangle& tri, uint32_t id, bool& ok) {
  GrugWaldTriangle w{};
  w.tri_id = id;
  w.k = 0;
  // A record that can never hit: n_u = n_v = 0 and an impossible barycentric (b_d = -1).
  w.b_d = -1.0f;
  w.c_d = -1.0f;
  ok = false;
  // Precomputation in double, rounded once to float.
  const double a[3] = {tri[0].x, tri[0].y, tri[0].z};
  const double b[3] = {tri[2].x - a[0], tri[2].y - a[1], tri[2].z - a[2]}; // A -> C
  const double c[3] = {tri[1].x - a[0], tri[1].y - a[1], tri[1].z - a[2]}; // A -> B
  const double n[3] = {c[1] * b[2] - c[2] * b[1], c[2] * b[0] - c[0] * b[2],
                       c[0] * b[1] - c[1] * b[0]};
  int k = 0;
  if (std::fabs(n[1]) > std::fabs(n[k]))
    k = 1;
  if (std::fabs(n[2]) > std::fabs(n[k]))
    k = 2;
  if (!(std::fabs(n[k]) > 0.0) || !std::isfinite(n[k]))
    return w;
  const int u = (k + 1) % 3;
  const int v = (k + 2) % 3;
  const double det = b[u] * c[v] - b[v] * c[u];
  if (!(std::fabs(det) > 0.0))
    return w;
  w.k = static_cast<uint32_t>(k);
  w.n_u = static_cast<float>(n[u] / n[k]);
  w.n_v = static_cast<float>(n[v] / n[k]);
  w.n_d = static_cast<float>((n[0] * a[0] + n[1] * a[1] + n[2] * a[2]) / n[k]);
  // beta along A->C, gamma along A->B, from (h - A) = beta * b + gamma * c in (u, v).
  w.b_nu = static_cast<float>(c[v] / det);
  w.b_nv = static_cast<float>(-c[u] / det);
  w.b_d = static_cast<float>((a[v] * c[u] - a[u] * c[v]) / det);
  w.c_nu = static_cast<float>(-b[v] / det);
  w.c_nv = static_cast<float>(b[u] / det);
  w.c_d = static_cast<float>((a[u] * b[v] - a[v] * b[u]) / det);
  ok = std::isfinite(w.n_u) && std::isfinite(w.n_v) && std::isfinite(w.n_d) &&
       std::isfinite(w.b_nu) && std::isfinite(w.b_nv) && std::isfinite(w.b_d) &&
       std::isfinite(w.c_nu) && std::isfinite(w.c_nv) && std::isfinite(w.c_d);
  if (!ok) {
    GrugWaldTriangle never{};
    never.tri_id = id;
    never.b_d = -1.0f;
    never.c_d = -1.0f;
    return never;
  }
  return w;
}

std::vector<GrugWaldTriangle> WaldTriangle::make_all(const std::vector<Triangle>& tris,
                                                     std::vector<uint8_t>* degenerate) {
  std::vector<GrugWaldTriangle> out(tris.size());
  if (degenerate)
    degenerate->assign(tris.size(), 0);
  for (size_t i = 0; i < tris.size(); ++i) {
    bool ok = false;
    out[i] = make(tris[i], static_cast<uint32_t>(i), ok);
    if (!ok && degenerate)
      (*degenerate)[i] = 1;
  }
  return out;
}

bool WaldTriangle::intersect(const GrugWaldTriangle& w, const Ray& ray, float t_lo, float t_hi,
                             float& t_best) {
  return wald_intersect(&w, ray.o, ray.d, t_lo, t_hi, &t_best) != 0;
}

} // namespace scene
