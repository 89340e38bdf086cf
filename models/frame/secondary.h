#pragma once
/// Secondary rays of a frame (docs/frame.md, "Secondary rays"): the run.* keys, the
/// GrugSecondary block the kernels read, each pixel's rays as the kernels make them
/// (firmware/include/secondary_rays.h), the native reference of the kernels' occluder query,
/// and the agreement of an occluder with Embree's.

#include "firmware/include/grug_layout.h"
#include "scenes/embree_tracer.h"
#include "scenes/grug_builder.h"
#include "scenes/kd_tracer.h"
#include "scenes/ray.h"
#include "scenes/scene_compiler.h"
#include "tlm/config.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace frame {

enum class RayKind : uint8_t { SHADOW, AO };
const char* kind_name(RayKind kind); ///< "shadow", "ao"

/// The run.* keys of the secondary rays.
struct SecondarySettings {
  bool shadows = false;
  uint32_t ao_rays = 0;
  std::string light = "auto";               ///< "x,y,z" in scene coordinates, or auto
  std::optional<glm::dvec3> light_position; ///< run.light's point; none: auto
  float ao_distance = 0.1f;                 ///< normalised units
  float tnear = 1e-4f;                      ///< normalised units
  uint32_t seed = 1;

  bool enabled() const { return shadows || ao_rays > 0; }
  uint32_t per_hit() const { return (shadows ? 1u : 0u) + ao_rays; }
  /// Declares and reads the keys; vp::ConfigError naming a bad value (a run.light that is not
  /// auto or three finite numbers).
  static SecondarySettings from_config(vp::Config& config);
};

/// The block the kernels read for `cs` (its regions not yet placed), the light in normalised
/// coordinates: run.light's point, else (auto) the view's `view_light` (normalised; the view
/// table's "light"), else above the middle of the scene box at nine tenths of its height.
GrugSecondary secondary_block(const SecondarySettings& s, const scene::CompiledScene& cs,
                              const std::optional<glm::vec3>& view_light = std::nullopt);

/// A secondary ray as the kernel traces it: hits with t in [t_lo, t_hi] occlude it.
struct SecondaryRay {
  scene::Ray ray{};
  float t_lo = 0.0f, t_hi = 0.0f;
  RayKind kind = RayKind::SHADOW;
  bool traced = false; ///< false: GRUG_NOT_TRACED (a shadow ray with the light behind)
};

/// The secondary rays of `pixel`, whose primary ray `primary` hit `hit`: the shadow ray first,
/// then the AO rays, exactly as frame_kernels.c makes them.
std::vector<SecondaryRay> secondary_rays(const GrugSecondary& block,
                                         const std::vector<GrugWaldTriangle>& wald,
                                         const scene::Ray& primary, const GrugHit& hit,
                                         uint32_t pixel);

/// The closest hit of `r` in [t_lo, t_hi] by the kd-tree from `root`, the ray clipped to
/// `bounds`: which triangle occludes a ray, where the kernels' any-hit queries say only whether.
scene::Hit closest_occluder(const scene::KdTracer& kd, uint32_t root, const scene::Aabb& bounds,
                            const SecondaryRay& r, scene::TraceCounters& c);

/// Whether secondary rays agree with Embree on being occluded (Embree's closest hit in
/// [t_lo, t_hi]). Where they differ but the one occluder's t lies within Agreement::T_REL_TOL
/// of an end of the range (a surface at the light, or at the AO distance), the ray agrees
/// through a tie.
class OcclusionAgreement {
public:
  /// `ours`: whether our query found an occluder, `occluder` which one (for the tie rule, where
  /// only ours is occluded); `embree`: Embree's closest hit in the range.
  void compare(const SecondaryRay& r, bool ours, const scene::Hit& occluder,
               const scene::Hit& embree);
  uint64_t rays() const { return m_rays; }
  uint64_t agreed() const { return m_agreed; }
  uint64_t ties() const { return m_ties; }
  double fraction() const {
    return m_rays ? static_cast<double>(m_agreed) / static_cast<double>(m_rays) : 1.0;
  }
  /// Disagreements by cause: "occluded by ours only", "occluded by Embree only".
  const std::map<std::string, uint64_t>& causes() const { return m_causes; }

private:
  uint64_t m_rays = 0, m_agreed = 0, m_ties = 0;
  std::map<std::string, uint64_t> m_causes;
};

} // namespace frame
