#include "models/frame/secondary.h"

#include "firmware/include/secondary_rays.h"
#include "scenes/agreement.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace frame {

const char* kind_name(RayKind kind) {
  return kind == RayKind::SHADOW ? "shadow" : "ao";
}

SecondarySettings SecondarySettings::from_config(vp::Config& c) {
  SecondarySettings s;
  s.shadows = c.get<bool>("run.shadows", false,
                          "trace a shadow ray from every primary hit toward the point light "
                          "run.light, in a second launch after the primary pass");
  s.ao_rays = c.get_in_range<uint32_t>(
      "run.ao_rays", 0, 0, GRUG_MAX_AO_RAYS,
      "ambient-occlusion rays per primary hit, cosine-distributed about the normal (0: none)");
  s.light = c.get<std::string>(
      "run.light", "auto",
      "the point light of the shadow rays, x,y,z in the scene's coordinates; auto: the view "
      "table's light for the scene, else above the middle of the scene box at nine tenths of "
      "its height");
  if (s.light != "auto") {
    std::istringstream in(s.light);
    std::string part;
    int n = 0;
    glm::dvec3 p(0.0);
    while (std::getline(in, part, ',')) {
      char* end = nullptr;
      const double v = n < 3 ? std::strtod(part.c_str(), &end) : 0.0;
      if (n >= 3 || part.empty() || *end || !std::isfinite(v)) {
        n = -1;
        break;
      }
      p[n++] = v;
    }
    if (n != 3)
      throw vp::ConfigError(fmt::format(
          "config key 'run.light': expected auto or x,y,z (three finite numbers), got '{}'",
          s.light));
    s.light_position = p;
  }
  const auto positive = [&](const char* key, double def, const char* desc) {
    const double v = c.get<double>(key, def, desc);
    if (!(v > 0.0 && v <= 4.0))
      throw vp::ConfigError(
          fmt::format("config key '{}': expected a value in (0, 4], got {}", key, v));
    return static_cast<float>(v);
  };
  s.ao_distance = positive("run.ao_distance", 0.1,
                           "length of an ambient-occlusion ray in normalised units (the scene's "
                           "longest side spans 2 - 2/64 of them)");
  s.tnear = positive("run.secondary_tnear", 1e-4,
                     "secondary rays count hits from this distance on (normalised units), so "
                     "that they do not hit the surface they start on");
  s.seed = c.get<uint32_t>("run.ao_seed", 1, "seed of the ambient-occlusion directions' hash");
  return s;
}

GrugSecondary secondary_block(const SecondarySettings& s, const scene::CompiledScene& cs,
                              const std::optional<glm::vec3>& view_light) {
  GrugSecondary b{};
  b.shadow_rays = s.shadows ? 1u : 0u;
  b.ao_rays = s.ao_rays;
  b.ao_distance = s.ao_distance;
  b.tnear = s.tnear;
  b.ao_seed = s.seed;
  glm::vec3 light;
  if (!s.light_position && view_light) {
    light = *view_light;
  } else if (!s.light_position) {
    const scene::Aabb& box = cs.kd_bounds;
    light = glm::vec3(0.5f * (box.lo.x + box.hi.x), box.lo.y + 0.9f * (box.hi.y - box.lo.y),
                      0.5f * (box.lo.z + box.hi.z));
  } else {
    light = cs.norm.to_normalised(glm::vec3(*s.light_position));
  }
  for (int k = 0; k < 3; ++k)
    b.light[k] = light[k];
  return b;
}

std::vector<SecondaryRay> secondary_rays(const GrugSecondary& block,
                                         const std::vector<GrugWaldTriangle>& wald,
                                         const scene::Ray& primary, const GrugHit& hit,
                                         uint32_t pixel) {
  std::vector<SecondaryRay> rays;
  float p[3], n[3];
  grug_sec_hit_point(primary.o, primary.d, hit.t, p);
  grug_sec_normal(&wald.at(hit.tri_id), primary.d, n);
  const auto add = [&](RayKind kind, const float dir[3], float t_hi, bool traced) {
    SecondaryRay r;
    r.kind = kind;
    r.traced = traced;
    r.t_lo = block.tnear;
    r.t_hi = t_hi;
    for (int k = 0; k < 3; ++k) {
      r.ray.o[k] = p[k];
      r.ray.d[k] = traced ? dir[k] : 0.0f;
    }
    rays.push_back(r);
  };
  float dir[3];
  if (block.shadow_rays) {
    float t_light = 0.0f;
    const bool traced = grug_sec_shadow_ray(p, n, block.light, dir, &t_light) != 0;
    add(RayKind::SHADOW, dir, t_light, traced);
  }
  for (uint32_t k = 0; k < block.ao_rays; ++k) {
    grug_sec_ao_dir(n, block.ao_seed, pixel, k, dir);
    add(RayKind::AO, dir, block.ao_distance, true);
  }
  return rays;
}

scene::Hit closest_occluder(const scene::KdTracer& kd, uint32_t root, const scene::Aabb& bounds,
                            const SecondaryRay& r, scene::TraceCounters& c) {
  scene::Hit hit;
  float inv_d[3], t0, t1;
  scene::KdTracer::inverse(r.ray, inv_d);
  if (!scene::KdTracer::clip_box(r.ray, inv_d, &bounds.lo.x, &bounds.hi.x, t0, t1))
    return hit;
  if (t1 > r.t_hi)
    t1 = r.t_hi;
  if (t0 <= t1)
    kd.traverse(root, r.ray, inv_d, t0, t1, r.t_lo, r.t_hi, hit, c);
  return hit;
}

void OcclusionAgreement::compare(const SecondaryRay& r, bool ours, const scene::Hit& occluder_ours,
                                 const scene::Hit& embree) {
  ++m_rays;
  if (ours == embree.hit()) {
    ++m_agreed;
    return;
  }
  const scene::Hit& occluder = ours ? occluder_ours : embree;
  const auto near = [](float t, float end) {
    return std::fabs(double(t) - end) <= scene::Agreement::T_REL_TOL * std::max(1.0, double(end));
  };
  if (occluder.hit() && (near(occluder.t, r.t_lo) || near(occluder.t, r.t_hi))) {
    ++m_agreed;
    ++m_ties;
    return;
  }
  ++m_causes[ours ? "occluded by ours only" : "occluded by Embree only"];
}

} // namespace frame
