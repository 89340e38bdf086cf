#include "scenes/scene.h"

namespace scene {

Aabb Scene::bounds() const {
  Aabb b;
  for (const Triangle& t : triangles)
    for (const glm::vec3& v : t)
      b.extend(v);
  return b;
}

} // namespace scene
