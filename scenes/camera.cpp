#include "scenes/camera.h"

#include "scenes/scene_error.h"

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace scene {

CameraSpec Camera::frame(const Aabb& bounds, float yfov_deg) {
  CameraSpec spec;
  const glm::vec3 center = 0.5f * (bounds.lo + bounds.hi);
  const float radius = 0.5f * glm::length(bounds.hi - bounds.lo);
  const glm::vec3 dir = glm::normalize(glm::vec3(0.45f, 0.35f, 1.0f));
  const float half = 0.5f * yfov_deg * 3.14159265f / 180.0f;
  spec.target = center;
  spec.position = center + dir * (1.05f * radius / std::sin(half));
  spec.up = glm::vec3(0.0f, 1.0f, 0.0f);
  spec.yfov_deg = yfov_deg;
  return spec;
}

Camera::Camera(const CameraSpec& spec, uint32_t width, uint32_t height)
    : m_width(width), m_height(height) {
  if (width == 0 || height == 0 || width > 16384 || height > 16384)
    throw SceneError(fmt::format("image size {}x{} outside 1..16384", width, height));
  if (!(spec.yfov_deg > 0.0f && spec.yfov_deg < 179.0f))
    throw SceneError(fmt::format("field of view {} deg outside (0, 179)", spec.yfov_deg));
  const auto finite = [](const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
  };
  const glm::vec3& p = spec.position;
  if (!finite(p) || std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) > MAX_POSITION)
    throw SceneError(fmt::format(
        "camera position ({}, {}, {}) in normalised scene units is not finite or is farther "
        "than {} from the scene centre on an axis (the scene spans [-1, 1]; the GrUG unit "
        "hashes o + t*d in float and needs the precision)",
        p.x, p.y, p.z, MAX_POSITION));
  if (!finite(spec.target))
    throw SceneError(
        fmt::format("camera target ({}, {}, {}) in normalised scene units is not finite",
                    spec.target.x, spec.target.y, spec.target.z));
  const glm::vec3 fwd = spec.target - spec.position;
  if (!(glm::length(fwd) > 0.0f) || !finite(fwd))
    throw SceneError(fmt::format("camera position and target coincide (both ({}, {}, {}) in "
                                 "normalised scene units): no view direction",
                                 p.x, p.y, p.z));
  const glm::vec3 w = glm::normalize(fwd);
  glm::vec3 right = glm::cross(w, spec.up);
  if (!(glm::length(right) > 1e-6f))
    right = glm::cross(w, std::abs(w.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(0, 0, 1));
  const glm::vec3 u = glm::normalize(right);
  const glm::vec3 v = glm::cross(u, w);
  const float h = std::tan(0.5f * spec.yfov_deg * 3.14159265f / 180.0f);
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  m_origin = spec.position;
  m_du = u * (2.0f * h * aspect / static_cast<float>(width));
  m_dv = -v * (2.0f * h / static_cast<float>(height));
  m_corner = w - u * (h * aspect) + v * h;
  // The four corner rays bound every primary ray's direction (the view spans less than 180
  // degrees, so none is zero when these are finite).
  for (const uint32_t y : {0u, height - 1})
    for (const uint32_t x : {0u, width - 1}) {
      const Ray r = primary_ray(x, y);
      const glm::vec3 d(r.d[0], r.d[1], r.d[2]);
      if (!finite(d) || !(glm::length(d) > 0.0f))
        throw SceneError(fmt::format("camera: the primary ray of pixel ({}, {}) has direction "
                                     "({}, {}, {}), not a finite non-zero vector",
                                     x, y, d.x, d.y, d.z));
    }
}

Ray Camera::primary_ray(uint32_t x, uint32_t y) const {
  Ray r;
  const float fx = static_cast<float>(x) + 0.5f;
  const float fy = static_cast<float>(y) + 0.5f;
  for (int k = 0; k < 3; ++k) {
    r.o[k] = m_origin[k];
    const float a = m_corner[k] + fx * m_du[k];
    r.d[k] = a + fy * m_dv[k];
  }
  return r;
}

std::vector<Ray> Camera::primary_rays() const {
  std::vector<Ray> rays;
  rays.reserve(static_cast<size_t>(m_width) * m_height);
  for (uint32_t y = 0; y < m_height; ++y)
    for (uint32_t x = 0; x < m_width; ++x)
      rays.push_back(primary_ray(x, y));
  return rays;
}

} // namespace scene
