#pragma once
/// The pinhole camera of the boot descriptor and its primary rays (see grug_layout.h for the
/// exact float evaluation order, which the firmware's ray generation reproduces).

#include "scenes/ray.h"
#include "scenes/scene.h"

#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

namespace scene {

class Camera {
public:
  /// A camera that frames `bounds` from a fixed diagonal direction.
  static CameraSpec frame(const Aabb& bounds, float yfov_deg = 45.0f);

  /// Farthest camera position from the scene centre, in normalised units (the scene spans
  /// [-1, 1]): the GrUG unit hashes o + t d in float and needs the precision.
  static constexpr float MAX_POSITION = 1024.0f;

  /// Throws SceneError naming the limit unless the position is finite with every |p_k| <=
  /// MAX_POSITION, the target finite and apart from it, the field of view in (0, 179) degrees
  /// and every primary ray's direction finite and non-zero.
  Camera(const CameraSpec& spec, uint32_t width, uint32_t height);

  Ray primary_ray(uint32_t x, uint32_t y) const;
  std::vector<Ray> primary_rays() const;

  const glm::vec3& origin() const { return m_origin; }
  const glm::vec3& corner() const { return m_corner; }
  const glm::vec3& du() const { return m_du; }
  const glm::vec3& dv() const { return m_dv; }
  uint32_t width() const { return m_width; }
  uint32_t height() const { return m_height; }

private:
  glm::vec3 m_origin, m_corner, m_du, m_dv;
  uint32_t m_width, m_height;
};

} // namespace scene
