/// Reference tracers: Wald intersection, the hash model, and agreement of the kd-tree and GrUG
/// tracers with Embree on cornell_box and on random scenes.

#include "scenes/agreement.h"
#include "scenes/embree_tracer.h"
#include "scenes/gltf_loader.h"
#include "scenes/grug_tracer.h"
#include "scenes/kd_tracer.h"
#include "scenes/scene_compiler.h"
#include "scenes/wald_triangle.h"
#include "tests/scene/random_scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace scene;

TEST(WaldTriangle, HitsInsideAndMissesOutside) {
  const Triangle t{glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)};
  bool ok = false;
  const GrugWaldTriangle w = WaldTriangle::make(t, 42, ok);
  ASSERT_TRUE(ok);
  EXPECT_EQ(w.k, 2u);
  EXPECT_EQ(w.tri_id, 42u);
  const float inf = std::numeric_limits<float>::infinity();
  float best = inf;
  EXPECT_TRUE(WaldTriangle::intersect(w, Ray{{0.25f, 0.25f, 2.0f}, {0, 0, -1}}, 0.0f, inf, best));
  EXPECT_FLOAT_EQ(best, 2.0f);
  best = inf;
  EXPECT_FALSE(WaldTriangle::intersect(w, Ray{{0.75f, 0.75f, 2.0f}, {0, 0, -1}}, 0.0f, inf, best));
  EXPECT_FALSE(WaldTriangle::intersect(w, Ray{{0.25f, 0.25f, 2.0f}, {0, 0, 1}}, 0.0f, inf, best));
  // Outside the accepted interval.
  EXPECT_FALSE(WaldTriangle::intersect(w, Ray{{0.25f, 0.25f, 2.0f}, {0, 0, -1}}, 0.0f, 1.5f, best));
}

TEST(WaldTriangle, DegenerateNeverHits) {
  const Triangle t{glm::vec3(0, 0, 0), glm::vec3(1, 1, 1), glm::vec3(2, 2, 2)};
  bool ok = true;
  const GrugWaldTriangle w = WaldTriangle::make(t, 1, ok);
  EXPECT_FALSE(ok);
  float best = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(WaldTriangle::intersect(w, Ray{{1, 1, 5}, {0, 0, -1}}, 0.0f, best, best));
}

TEST(GrugTracer, HashModelIsExactAtCellBoundaries) {
  EXPECT_EQ(GrugTracer::cell_index(-1.0f, 512), 0u);
  EXPECT_EQ(GrugTracer::cell_index(1.0f, 512), 511u);
  EXPECT_EQ(GrugTracer::cell_index(0.5f, 512), 384u);
  // The float just below 0.5: (x + 1) rounds to 1.5 in float, but the exact cell is 383.
  EXPECT_EQ(GrugTracer::cell_index(std::nextafter(0.5f, 0.0f), 512), 383u);
  EXPECT_EQ(GrugTracer::cell_index(std::nextafter(-0.5f, 0.0f), 512), 128u);
  EXPECT_EQ(GrugTracer::cell_index(-0.5f, 512), 128u);
  EXPECT_EQ(GrugTracer::cell_index(std::nextafter(-0.5f, -1.0f), 512), 127u);
  EXPECT_EQ(GrugTracer::cell_index(0.0f, 128), 64u);
  EXPECT_EQ(GrugTracer::cell_index(-2.0f, 128), 0u);
}

namespace {

void check_agreement(const CompiledScene& cs, const std::vector<Ray>& rays, double min_fraction,
                     std::initializer_list<uint32_t> grids) {
  const EmbreeTracer embree(cs.scene.triangles);
  std::vector<Hit> ref;
  uint64_t hits = 0;
  for (const Ray& r : rays) {
    ref.push_back(embree.trace(r));
    hits += ref.back().hit();
  }
  ASSERT_GT(hits, rays.size() / 10) << "the rays should mostly see geometry";
  const KdTracer kd(cs.kd.nodes, cs.kd.indices, cs.wald);
  Agreement a("kdtree", cs.scene.triangles);
  TraceCounters c;
  for (size_t i = 0; i < rays.size(); ++i)
    a.compare(static_cast<uint32_t>(i), rays[i],
              kd.trace(cs.kd_root, &cs.kd_bounds.lo.x, &cs.kd_bounds.hi.x, rays[i], c), ref[i],
              &embree);
  EXPECT_GE(a.fraction(), min_fraction) << a.to_json().dump();
  for (uint32_t grid : grids) {
    GrugParams p;
    p.grid = grid;
    const GrugStructure g = GrugBuilder::build(cs.scene.triangles, cs.degenerate, p);
    const GrugTracer gt(g, cs.wald);
    Agreement ag("grug", cs.scene.triangles);
    for (size_t i = 0; i < rays.size(); ++i)
      ag.compare(static_cast<uint32_t>(i), rays[i], gt.trace(rays[i], c), ref[i], &embree);
    EXPECT_GE(ag.fraction(), min_fraction) << "grid " << grid << ": " << ag.to_json().dump();
  }
}

} // namespace

TEST(Tracers, AgreeWithEmbreeOnCornellBox) {
  Scene s = GltfLoader::load_file(std::string(GRUG_SOURCE_DIR) + "/scenes/cornell_box.glb");
  const CompiledScene cs = SceneCompiler::compile(std::move(s));
  const Camera cam(Camera::frame(cs.kd_bounds), 128, 128);
  check_agreement(cs, cam.primary_rays(), 1.0, {32, 128});
}

TEST(Tracers, AgreeWithEmbreeOnRandomScenesAndRays) {
  for (uint32_t seed : {11u, 12u}) {
    Scene s;
    s.source = "random";
    s.triangles = scene_test::random_triangles(4000, 0.08f, seed);
    const CompiledScene cs = SceneCompiler::compile(std::move(s));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<Ray> rays;
    for (int i = 0; i < 20000; ++i) {
      // Origins outside the cube aiming at points inside it, and origins inside it.
      const glm::vec3 target(u(rng), u(rng), u(rng));
      const glm::vec3 origin =
          i % 2 ? glm::vec3(u(rng), u(rng), u(rng)) * 3.0f : glm::vec3(u(rng), u(rng), u(rng));
      const glm::vec3 d = target - origin;
      rays.push_back(Ray{{origin.x, origin.y, origin.z}, {d.x, d.y, d.z}});
    }
    // Axis-parallel rays exercise the d == 0 paths.
    for (int i = 0; i < 2000; ++i)
      rays.push_back(Ray{{u(rng), u(rng), 3.0f}, {0.0f, 0.0f, -1.0f}});
    check_agreement(cs, rays, 0.9999, {16, 64});
  }
}
