#include "scenes/embree_tracer.h"

#include "scenes/scene_error.h"

#include <fmt/format.h>

#include <limits>

namespace scene {

EmbreeTracer::EmbreeTracer(const std::vector<Triangle>& tris) {
  m_device = rtcNewDevice("threads=1");
  if (!m_device)
    throw SceneError(fmt::format("Embree: rtcNewDevice failed (error {})",
                                 static_cast<int>(rtcGetDeviceError(nullptr))));
  m_scene = rtcNewScene(m_device);
  rtcSetSceneFlags(m_scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  rtcSetSceneBuildQuality(m_scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(m_device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), tris.size() * 3));
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), tris.size()));
  if (!v || !idx)
    throw SceneError("Embree: buffer allocation failed");
  for (size_t i = 0; i < tris.size(); ++i) {
    for (int j = 0; j < 3; ++j) {
      v[9 * i + 3 * j + 0] = tris[i][j].x;
      v[9 * i + 3 * j + 1] = tris[i][j].y;
      v[9 * i + 3 * j + 2] = tris[i][j].z;
      idx[3 * i + j] = static_cast<unsigned>(3 * i + j);
    }
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(m_scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(m_scene);
  const RTCError err = rtcGetDeviceError(m_device);
  if (err != RTC_ERROR_NONE)
    throw SceneError(fmt::format("Embree: scene build failed (error {})", static_cast<int>(err)));
}

EmbreeTracer::~EmbreeTracer() {
  if (m_scene)
    rtcReleaseScene(m_scene);
  if (m_device)
    rtcReleaseDevice(m_device);
}

namespace {

struct CollectContext {
  RTCIntersectContext ctx; // first member: Embree passes this pointer back
  std::vector<Hit>* hits;
};

void collect(const RTCFilterFunctionNArguments* args) {
  auto* cc = reinterpret_cast<const CollectContext*>(args->context);
  RTCRay* ray = reinterpret_cast<RTCRay*>(args->ray);
  RTCHit* hit = reinterpret_cast<RTCHit*>(args->hit);
  if (args->valid[0] != 0) {
    Hit h;
    h.t = ray->tfar;
    h.tri = hit->primID;
    cc->hits->push_back(h);
  }
  args->valid[0] = 0;
}

RTCRayHit make_ray(const Ray& ray, float t_max, float t_min = 0.0f) {
  RTCRayHit rh{};
  rh.ray.org_x = ray.o[0];
  rh.ray.org_y = ray.o[1];
  rh.ray.org_z = ray.o[2];
  rh.ray.dir_x = ray.d[0];
  rh.ray.dir_y = ray.d[1];
  rh.ray.dir_z = ray.d[2];
  rh.ray.tnear = t_min;
  rh.ray.tfar = t_max;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

} // namespace

std::vector<Hit> EmbreeTracer::all_hits(const Ray& ray, float t_max) const {
  std::vector<Hit> hits;
  CollectContext cc;
  rtcInitIntersectContext(&cc.ctx);
  cc.ctx.filter = collect;
  cc.hits = &hits;
  RTCRayHit rh = make_ray(ray, t_max);
  rtcIntersect1(m_scene, &cc.ctx, &rh);
  return hits;
}

Hit EmbreeTracer::trace(const Ray& ray) const {
  return trace(ray, 0.0f, std::numeric_limits<float>::infinity());
}

Hit EmbreeTracer::trace(const Ray& ray, float t_min, float t_max) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh = make_ray(ray, t_max, t_min);
  rtcIntersect1(m_scene, &ctx, &rh);
  Hit h;
  if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
    h.t = rh.ray.tfar;
    h.tri = rh.hit.primID;
  }
  return h;
}

} // namespace scene
