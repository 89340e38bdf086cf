/// Reference tracers: Wald intersection, the hash model, and agreement of the kd-tree, BVH and
/// GrUG (kd and BVH subtrees) tracers with Embree on cornell_box, on random scenes, on planar
/// geometry in split planes, on interior views of every bundled scene and on the bundled objects;
/// their any-hit queries against their own closest hits; the firmware headers' C build against
/// the C++ tracers.

#include "scenes/agreement.h"
#include "scenes/bvh_builder.h"
#include "scenes/bvh_tracer.h"
#include "scenes/embree_tracer.h"
#include "scenes/gltf_loader.h"
#include "scenes/grug_tracer.h"
#include "scenes/kd_tracer.h"
#include "scenes/scene_compiler.h"
#include "scenes/wald_triangle.h"
#include "tests/scene/random_scene.h"

#include "models/grug_core/grug_hash.h"
#include "models/grug_core/grug_projection.h"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <random>

using namespace scene;

// tests/scene/traverse_check.c: the firmware headers compiled as C.
extern "C" {
float grug_traverse_c_group_tmax(const float o[3], const float d[3], const GrugGroup* g,
                                 float tmin);
int grug_traverse_c_kd(const GrugKdNode* nodes, const uint32_t* indices,
                       const GrugWaldTriangle* tris, uint32_t root, const float lo[3],
                       const float hi[3], const float o[3], const float d[3], GrugHit* hit);
int grug_traverse_c_kd_occluded(const GrugKdNode* nodes, const uint32_t* indices,
                                const GrugWaldTriangle* tris, uint32_t root, const float lo[3],
                                const float hi[3], const float o[3], const float d[3], float t_lo,
                                float t_hi, uint32_t counts[3]);
int grug_traverse_c_bvh(const GrugBvhNode* nodes, const uint32_t* indices,
                        const GrugWaldTriangle* tris, uint32_t root, const float o[3],
                        const float d[3], float t_lo, float t_hi, GrugHit* hit, uint32_t counts[3]);
int grug_traverse_c_bvh_occluded(const GrugBvhNode* nodes, const uint32_t* indices,
                                 const GrugWaldTriangle* tris, uint32_t root, const float o[3],
                                 const float d[3], float t_lo, float t_hi, uint32_t counts[3]);
}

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

TEST(GrugTracer, UnitCellIsTheExactHashAtCellBoundaries) {
  // The x index of o = (x, -1, -1), d = 0, at t = 0: the unit's hash, exact floor.
  const auto ix = [](float x, uint32_t log2) {
    return GrugTracer::unit_cell(Ray{{x, -1.0f, -1.0f}, {0.0f, 0.0f, 0.0f}}, 0.0f, log2) >>
           (2 * log2);
  };
  EXPECT_EQ(ix(-1.0f, 9), 0u);
  EXPECT_EQ(ix(1.0f, 9), 511u);
  EXPECT_EQ(ix(0.5f, 9), 384u);
  // The float just below 0.5: (x + 1) rounds to 1.5 in float, but the exact cell is 383.
  EXPECT_EQ(ix(std::nextafter(0.5f, 0.0f), 9), 383u);
  EXPECT_EQ(ix(std::nextafter(-0.5f, 0.0f), 9), 128u);
  EXPECT_EQ(ix(-0.5f, 9), 128u);
  EXPECT_EQ(ix(std::nextafter(-0.5f, -1.0f), 9), 127u);
  EXPECT_EQ(ix(-0.0f, 7), 64u);
  EXPECT_EQ(ix(-2.0f, 7), 0u);
  EXPECT_EQ(ix(std::nextafter(0.0f, -1.0f), 4), 7u);
}

namespace {

/// Rays for the traversal test: random ones, and rays lying in cell faces, running along cell
/// edges, through cell corners, axis-parallel with +0/-0 components, from outside the cube.
std::vector<Ray> special_rays(uint32_t grid, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uniform_int_distribution<uint32_t> plane_index(0, grid);
  const auto plane = [&] { return static_cast<float>(plane_index(rng)) * 2.0f / grid - 1.0f; };
  const auto sign = [&] { return u(rng) < 0.0f ? -1.0f : 1.0f; };
  std::vector<Ray> rays;
  for (int i = 0; i < 300; ++i) {
    // Random origin inside or outside, random direction.
    rays.push_back(Ray{{u(rng) * 2.0f, u(rng) * 2.0f, u(rng) * 2.0f}, {u(rng), u(rng), u(rng)}});
    // In a cell face plane (x = plane, d_x = +-0).
    rays.push_back(Ray{{plane(), u(rng), u(rng)}, {i % 2 ? 0.0f : -0.0f, u(rng), u(rng)}});
    // Along a cell edge (x, y on planes), axis-parallel in z, from outside the cube.
    rays.push_back(Ray{{plane(), plane(), 1.5f * sign()}, {0.0f, -0.0f, u(rng)}});
    // Through cell corners: from a corner along a diagonal hitting a corner every cell.
    const float step = 2.0f / static_cast<float>(grid);
    rays.push_back(Ray{{plane(), plane(), plane()}, {sign() * step, sign() * step, sign() * step}});
    // Across a face: starting on a plane, leaving backwards through it.
    rays.push_back(Ray{{plane(), u(rng), u(rng)}, {-std::fabs(u(rng)), u(rng), u(rng)}});
    // Axis-parallel along each axis, origin on a plane of that axis.
    const int a = i % 3;
    Ray r{{u(rng), u(rng), u(rng)}, {0.0f, -0.0f, 0.0f}};
    r.o[a] = plane();
    r.d[a] = sign();
    rays.push_back(r);
  }
  return rays;
}

} // namespace

TEST(GrugTracer, StepsFollowTheUnitExactlyAndEveryRayTerminates) {
  Scene s;
  s.source = "random";
  s.triangles = scene_test::random_triangles(300, 0.05f, 21); // sparse: most rays pass through
  const CompiledScene cs = SceneCompiler::compile(std::move(s));
  for (uint32_t log2 : {7u, 9u}) {
    const grug::GridSize grid(log2);
    const uint32_t n = grid.cells_per_axis();
    GrugParams params;
    params.grid = n;
    const GrugStructure g = GrugBuilder::build(cs.scene.triangles, cs.excluded, params);
    const GrugTracer tracer(g, cs.wald, cs.kd_bounds);
    const KdTracer kd(cs.kd.nodes, cs.kd.indices, cs.wald);
    // The unit: projection and hash; the cell's axis indices; whether p is in [-1, 1)^3.
    const auto unit_point = [](const Ray& r, float t, float p[3]) {
      for (int k = 0; k < 3; ++k)
        p[k] = grug::project_axis(r.o[k], r.d[k], t);
    };
    const auto in_scene = [](const float p[3]) {
      return p[0] >= -1.0f && p[0] < 1.0f && p[1] >= -1.0f && p[1] < 1.0f && p[2] >= -1.0f &&
             p[2] < 1.0f;
    };
    const auto cell_in_group = [&](const float p[3], const GrugGroup& box) {
      for (int k = 0; k < 3; ++k) {
        const uint32_t c = grug::hash_axis(grug::float_bits(p[k]), grid).index;
        const auto lo = static_cast<uint32_t>((double{box.lo[k]} + 1.0) * n / 2.0);
        const auto hi = static_cast<uint32_t>((double{box.hi[k]} + 1.0) * n / 2.0);
        if (c < lo || c >= hi)
          return false;
      }
      return true;
    };
    uint64_t steps_total = 0;
    uint64_t traversed = 0;
    uint64_t c_kd_hits = 0;
    for (const Ray& r : special_rays(n, 100 + log2)) {
      std::vector<GrugStep> steps;
      TraceCounters c;
      const Hit h = tracer.trace(r, c, &steps);
      // The baseline kernel's C build gives the native kd tracer's hit bit for bit.
      GrugHit ch{0.0f, GRUG_NO_HIT};
      grug_traverse_c_kd(cs.kd.nodes.data(), cs.kd.indices.data(), cs.wald.data(), cs.kd_root,
                         &cs.kd_bounds.lo.x, &cs.kd_bounds.hi.x, r.o, r.d, &ch);
      const Hit kh = kd.trace(cs.kd_root, &cs.kd_bounds.lo.x, &cs.kd_bounds.hi.x, r, c);
      ASSERT_EQ(ch.tri_id, kh.tri);
      ASSERT_EQ(grug::float_bits(ch.t), grug::float_bits(kh.t));
      c_kd_hits += kh.hit();
      ASSERT_LE(steps.size(), 3u * n) << "more groups than cells crossed";
      steps_total += steps.size();
      for (size_t i = 0; i < steps.size(); ++i) {
        const GrugStep& st = steps[i];
        float p[3];
        unit_point(r, st.t_min, p);
        ASSERT_TRUE(in_scene(p)) << "step " << i << " hashes outside the scene";
        const grug::CellHash cell = grug::hash_point(p[0], p[1], p[2], grid);
        ASSERT_EQ(cell.errors, 0u);
        ASSERT_EQ(st.cell, cell.cell) << "step " << i;
        ASSERT_EQ(st.group, g.entry(cell.cell)) << "step " << i;
        const GrugGroup& box = g.groups[st.group];
        ASSERT_GT(st.t_max, st.t_min);
        ASSERT_EQ(grug::float_bits(grug_traverse_c_group_tmax(r.o, r.d, &box, st.t_min)),
                  grug::float_bits(st.t_max))
            << "the C build of grug_traverse.h differs";
        // The exact exit: still in the group just below t_max, out of it (or the scene) at it.
        float q[3];
        unit_point(r, std::nextafter(st.t_max, 0.0f), q);
        ASSERT_TRUE(cell_in_group(q, box)) << "step " << i << " skips part of its group";
        unit_point(r, st.t_max, q);
        ASSERT_TRUE(!in_scene(q) || !cell_in_group(q, box)) << "step " << i << " stays";
        if (i > 0) {
          ASSERT_EQ(st.t_min, steps[i - 1].t_max);
          ASSERT_NE(st.group, steps[i - 1].group);
        }
      }
      // The loop starts at the scene-box clip of the kd-tree kernel (the triangles' bounds)
      // and runs until tmin reaches the clip's exit.
      float inv_d[3];
      KdTracer::inverse(r, inv_d);
      float t_enter = 0.0f;
      float t_exit = 0.0f;
      const bool meets =
          KdTracer::clip_box(r, inv_d, &cs.kd_bounds.lo.x, &cs.kd_bounds.hi.x, t_enter, t_exit) &&
          t_enter <= t_exit; // one point is enough for a step
      ASSERT_EQ(meets, !steps.empty());
      if (steps.empty())
        continue;
      ASSERT_EQ(grug::float_bits(steps.front().t_min), grug::float_bits(t_enter));
      if (h.hit())
        continue;
      // A ray that missed everything went from the scene entry to its exit.
      ++traversed;
      ASSERT_TRUE(steps.back().t_min < t_exit || steps.size() == 1);
      ASSERT_GE(steps.back().t_max, t_exit);
    }
    EXPECT_GT(traversed, 500u);
    EXPECT_GT(c_kd_hits, 20u);
    EXPECT_GT(steps_total, 3u * traversed) << "rays should cross several groups";
  }
}

namespace {

/// Wald's test is not watertight: a ray through an edge may miss both triangles that share it
/// (or hit the farther one), which the agreement check names as an edge cause. Every other
/// disagreement is a traversal or builder fault.
void expect_only_edge_causes(const Agreement& a) {
  for (const auto& [cause, rays] : a.causes())
    EXPECT_EQ(cause.rfind("edge", 0), 0u)
        << rays << " rays: " << cause << " " << a.to_json().dump();
}

/// A tracer's any-hit query against its own closest hits: occluded(ray, 0, inf) exactly when the
/// ray hits and, for a hit at t, occluded(ray, 0, t) but not occluded(ray, 0, the float below t)
/// (the any-hit traversal visits a subset of what the closest-hit one visits, with the same
/// arithmetic, so this holds exactly).
void expect_any_hit_consistent(const std::string& name, const std::vector<Ray>& rays,
                               const std::vector<Hit>& closest,
                               const std::function<bool(const Ray&, float, float)>& occluded) {
  const float inf = std::numeric_limits<float>::infinity();
  uint64_t bad = 0;
  std::string first;
  for (size_t i = 0; i < rays.size(); ++i) {
    const Hit& h = closest[i];
    const bool any = occluded(rays[i], 0.0f, inf);
    const bool at = h.hit() && occluded(rays[i], 0.0f, h.t);
    const bool below = h.hit() && occluded(rays[i], 0.0f, std::nextafter(h.t, -inf));
    if (any != h.hit() || (h.hit() && (!at || below))) {
      if (bad++ == 0)
        first = fmt::format("ray {}: closest {} t {:.9g}; occluded to inf {}, to t {}, below t {}",
                            i, h.tri, h.t, any, at, below);
    }
  }
  EXPECT_EQ(bad, 0u) << name << ": " << first;
}

/// Rays from the points where `hits` are toward a light above the scene (shadow rays: the light
/// at t = 1), for the rays that hit; the origins moved `offset` of the way toward the light.
std::vector<Ray> light_rays(const CompiledScene& cs, const std::vector<Ray>& rays,
                            const std::vector<Hit>& hits, float offset) {
  const glm::vec3 lo = cs.kd_bounds.lo, hi = cs.kd_bounds.hi;
  const glm::vec3 light = lo + (hi - lo) * glm::vec3(0.3f, 1.7f, 0.6f);
  std::vector<Ray> out;
  for (size_t i = 0; i < rays.size(); ++i) {
    if (!hits[i].hit())
      continue;
    Ray r;
    for (int k = 0; k < 3; ++k) {
      const float p = rays[i].o[k] + hits[i].t * rays[i].d[k];
      r.o[k] = p + offset * (light[k] - p);
      r.d[k] = light[k] - r.o[k];
    }
    out.push_back(r);
  }
  return out;
}

/// One tracer's closest hit and any-hit query (t_lo, t_hi) of a ray. `on_surface`: its closest
/// hit is checked on rays starting exactly on a surface too. Not for the kd-tree's: a ray
/// starting in a split plane visits the far child over [0, 0] (kd_traverse.h), pushed below
/// entries of larger t0, and the closest-hit traversal stops at the first of those beyond its
/// hit, so it misses a triangle at t = 0 there when a farther one is hit first (Embree and
/// kd_occluded find it; bart_kitchen's interior views have 196 such shadow rays in 20,710).
struct TracerUnderTest {
  std::string name;
  std::function<Hit(const Ray&)> trace;
  std::function<bool(const Ray&, float, float)> occluded;
  bool on_surface;
};

/// The first tracer's answers to "is the light occluded" on the shadow rays, which every other
/// tracer must give too (they test the same triangles with the same arithmetic).
struct ShadowAnswers {
  std::string tracer;
  std::vector<bool> lit_off, lit_on;
};

/// Every tracer's any-hit query checked against its hits on `rays` and on shadow rays from
/// Embree's hits toward a light (starting just off the surface, and for `on_surface` tracers
/// exactly on it); and every tracer's shadow answers on both sets those of `first`.
void check_any_hit(const CompiledScene& cs, const std::vector<Ray>& rays,
                   const std::vector<Hit>& ref, const std::vector<TracerUnderTest>& tracers,
                   ShadowAnswers& first) {
  const std::vector<Ray> off = light_rays(cs, rays, ref, 1e-3f);
  const std::vector<Ray> on = light_rays(cs, rays, ref, 0.0f);
  if (first.tracer.empty())
    first.tracer = tracers.front().name;
  const auto closest = [](const TracerUnderTest& t, const std::vector<Ray>& set) {
    std::vector<Hit> h;
    h.reserve(set.size());
    for (const Ray& r : set)
      h.push_back(t.trace(r));
    return h;
  };
  const auto same_answers = [&](const TracerUnderTest& t, const std::vector<Ray>& set,
                                std::vector<bool>& lit, const char* what) {
    uint64_t differ = 0;
    for (size_t i = 0; i < set.size(); ++i) {
      const bool occ = t.occluded(set[i], 0.0f, 1.0f);
      if (lit.size() < set.size())
        lit.push_back(!occ);
      else
        differ += lit[i] == occ;
    }
    EXPECT_EQ(differ, 0u) << t.name << ": " << what << " shadow rays occluded unlike "
                          << first.tracer;
  };
  for (const TracerUnderTest& t : tracers) {
    expect_any_hit_consistent(t.name + " primary", rays, closest(t, rays), t.occluded);
    expect_any_hit_consistent(t.name + " shadow", off, closest(t, off), t.occluded);
    if (t.on_surface)
      expect_any_hit_consistent(t.name + " shadow from the surface", on, closest(t, on),
                                t.occluded);
    same_answers(t, off, first.lit_off, "off-surface");
    same_answers(t, on, first.lit_on, "on-surface");
  }
}

/// Every ray through the kd-tree and the BVH (C++ and the firmware's C headers, bit for bit alike)
/// and through GrUG with kd and with BVH subtrees at each grid agrees with Embree, in at least
/// `min_fraction` of rays and otherwise only at triangle edges; GrUG+BVH agrees with GrUG+kd as
/// well; every tracer's any-hit query agrees with its closest hits (check_any_hit).
void check_agreement(const CompiledScene& cs, const std::vector<Ray>& rays, double min_fraction,
                     std::initializer_list<uint32_t> grids) {
  const EmbreeTracer embree(cs.scene.triangles);
  const float inf = std::numeric_limits<float>::infinity();
  const float* lo = &cs.kd_bounds.lo.x;
  const float* hi = &cs.kd_bounds.hi.x;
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
  for (size_t i = 0; i < rays.size(); ++i) {
    const Hit h = kd.trace(cs.kd_root, lo, hi, rays[i], c);
    a.compare(static_cast<uint32_t>(i), rays[i], h, ref[i], &embree);
    // The C build of kd_traverse.h (the firmware's) returns the same hit bit for bit.
    GrugHit ch{0.0f, GRUG_NO_HIT};
    grug_traverse_c_kd(cs.kd.nodes.data(), cs.kd.indices.data(), cs.wald.data(), cs.kd_root, lo, hi,
                       rays[i].o, rays[i].d, &ch);
    ASSERT_EQ(ch.tri_id, h.tri) << "ray " << i;
    ASSERT_EQ(grug::float_bits(ch.t), grug::float_bits(h.t)) << "ray " << i;
    // And kd_occluded the same answer with the same work as KdTracer::occluded.
    for (const float t_hi : {inf, h.hit() ? h.t : 1.0f}) {
      TraceCounters cc;
      uint32_t counts[3];
      const bool occ = kd.occluded(cs.kd_root, lo, hi, rays[i], 0.0f, t_hi, cc);
      ASSERT_EQ(grug_traverse_c_kd_occluded(cs.kd.nodes.data(), cs.kd.indices.data(),
                                            cs.wald.data(), cs.kd_root, lo, hi, rays[i].o,
                                            rays[i].d, 0.0f, t_hi, counts) != 0,
                occ)
          << "ray " << i;
      ASSERT_EQ(counts[0], cc.inner_steps) << "ray " << i;
      ASSERT_EQ(counts[1], cc.leaves) << "ray " << i;
      ASSERT_EQ(counts[2], cc.tests) << "ray " << i;
    }
  }
  EXPECT_GE(a.fraction(), min_fraction) << a.to_json().dump();
  expect_only_edge_causes(a);

  // The BVH baseline, and the C build of bvh_traverse.h bit for bit, work counts included.
  BvhArrays bvh;
  BvhStats bvh_stats;
  const uint32_t bvh_root = BvhBuilder(cs.scene.triangles).build_all(cs.excluded, bvh, bvh_stats);
  const BvhTracer bt(bvh.nodes, bvh.indices, cs.wald);
  Agreement ab("bvh", cs.scene.triangles);
  for (size_t i = 0; i < rays.size(); ++i) {
    const Hit h = bt.trace(bvh_root, lo, hi, rays[i], c);
    ab.compare(static_cast<uint32_t>(i), rays[i], h, ref[i], &embree);
    float inv_d[3];
    KdTracer::inverse(rays[i], inv_d);
    for (const float t_hi : {inf, h.hit() ? h.t : 1.0f}) {
      Hit nh;
      TraceCounters nc;
      const bool found = bt.traverse(bvh_root, rays[i], inv_d, 0.0f, t_hi, nh, nc);
      GrugHit ch{0.0f, GRUG_NO_HIT};
      uint32_t counts[3];
      ASSERT_EQ(grug_traverse_c_bvh(bvh.nodes.data(), bvh.indices.data(), cs.wald.data(), bvh_root,
                                    rays[i].o, rays[i].d, 0.0f, t_hi, &ch, counts) != 0,
                found)
          << "ray " << i;
      ASSERT_EQ(ch.tri_id, nh.tri) << "ray " << i;
      ASSERT_EQ(grug::float_bits(ch.t), grug::float_bits(nh.t)) << "ray " << i;
      ASSERT_EQ(counts[0], nc.inner_steps) << "ray " << i;
      ASSERT_EQ(counts[1], nc.leaves) << "ray " << i;
      ASSERT_EQ(counts[2], nc.tests) << "ray " << i;
      TraceCounters oc;
      const bool occ = bt.occluded_in(bvh_root, rays[i], inv_d, 0.0f, t_hi, oc);
      ASSERT_EQ(grug_traverse_c_bvh_occluded(bvh.nodes.data(), bvh.indices.data(), cs.wald.data(),
                                             bvh_root, rays[i].o, rays[i].d, 0.0f, t_hi,
                                             counts) != 0,
                occ)
          << "ray " << i;
      ASSERT_EQ(counts[0], oc.inner_steps) << "ray " << i;
      ASSERT_EQ(counts[1], oc.leaves) << "ray " << i;
      ASSERT_EQ(counts[2], oc.tests) << "ray " << i;
    }
  }
  EXPECT_GE(ab.fraction(), min_fraction) << ab.to_json().dump();
  expect_only_edge_causes(ab);

  std::vector<TracerUnderTest> tracers{
      {"kdtree", [&](const Ray& r) { return kd.trace(cs.kd_root, lo, hi, r, c); },
       [&](const Ray& r, float t_lo, float t_hi) {
         return kd.occluded(cs.kd_root, lo, hi, r, t_lo, t_hi, c);
       },
       false},
      {"bvh", [&](const Ray& r) { return bt.trace(bvh_root, lo, hi, r, c); },
       [&](const Ray& r, float t_lo, float t_hi) {
         return bt.occluded(bvh_root, lo, hi, r, t_lo, t_hi, c);
       },
       true}};
  ShadowAnswers shadows;
  check_any_hit(cs, rays, ref, tracers, shadows);

  for (uint32_t grid : grids) {
    GrugParams p;
    p.grid = grid;
    const GrugStructure g = GrugBuilder::build(cs.scene.triangles, cs.excluded, p);
    p.subtree = SubtreeKind::BVH;
    const GrugStructure gb = GrugBuilder::build(cs.scene.triangles, cs.excluded, p);
    const GrugTracer gt(g, cs.wald, cs.kd_bounds);
    const GrugTracer gbt(gb, cs.wald, cs.kd_bounds);
    Agreement ag("grug", cs.scene.triangles);
    Agreement agb("grug_bvh", cs.scene.triangles);
    Agreement against_kd("grug_bvh against grug", cs.scene.triangles);
    for (size_t i = 0; i < rays.size(); ++i) {
      const Hit hk = gt.trace(rays[i], c);
      const Hit hb = gbt.trace(rays[i], c);
      ag.compare(static_cast<uint32_t>(i), rays[i], hk, ref[i], &embree);
      agb.compare(static_cast<uint32_t>(i), rays[i], hb, ref[i], &embree);
      against_kd.compare(static_cast<uint32_t>(i), rays[i], hb, hk, &embree);
    }
    EXPECT_GE(ag.fraction(), min_fraction) << "grid " << grid << ": " << ag.to_json().dump();
    expect_only_edge_causes(ag);
    EXPECT_GE(agb.fraction(), min_fraction) << "grid " << grid << ": " << agb.to_json().dump();
    expect_only_edge_causes(agb);
    EXPECT_GE(against_kd.fraction(), min_fraction)
        << "grid " << grid << ": " << against_kd.to_json().dump();
    expect_only_edge_causes(against_kd);
    check_any_hit(
        cs, rays, ref,
        {{fmt::format("grug {}", grid), [&](const Ray& r) { return gt.trace(r, c); },
          [&](const Ray& r, float t_lo, float t_hi) { return gt.occluded(r, t_lo, t_hi, c); },
          false},
         {fmt::format("grug_bvh {}", grid), [&](const Ray& r) { return gbt.trace(r, c); },
          [&](const Ray& r, float t_lo, float t_hi) { return gbt.occluded(r, t_lo, t_hi, c); },
          true}},
        shadows);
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

// An interior view of planar geometry in split planes (issue: kd-tree misses seen from inside
// a hall): a floor of large quads at y = 0 over a ground plane at y = -1, walls at x = +-0.5
// and z = -1, all on grid and likely split planes (the scene spans [-1, 1]^3, so the normaliser
// keeps 0 and +-0.5 exact), triangles larger than the cells they straddle, clutter above the
// floor; rays from inside the hall down through the floor, grazing it, starting on it and on a
// wall. Every tracer must agree with Embree.
TEST(Tracers, AgreeWithEmbreeOnPlanarTrianglesInSplitPlanes) {
  Scene s;
  s.source = "planar hall";
  const auto quad = [&](glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
    s.triangles.push_back({a, b, c});
    s.triangles.push_back({a, c, d});
  };
  quad({-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}); // ground
  for (int i = 0; i < 4; ++i)                               // floor tiles, 0.5 wide
    for (int j = 0; j < 4; ++j) {
      const float x0 = -1.0f + 0.5f * static_cast<float>(i),
                  z0 = -1.0f + 0.5f * static_cast<float>(j);
      quad({x0, 0, z0}, {x0 + 0.5f, 0, z0}, {x0 + 0.5f, 0, z0 + 0.5f}, {x0, 0, z0 + 0.5f});
    }
  quad({-0.5f, 0, -1}, {-0.5f, 1, -1}, {-0.5f, 1, 0.5f}, {-0.5f, 0, 0.5f}); // walls
  quad({0.5f, 0, -1}, {0.5f, 1, -1}, {0.5f, 1, 0.5f}, {0.5f, 0, 0.5f});
  quad({-0.5f, 0, -1}, {0.5f, 0, -1}, {0.5f, 1, -1}, {-0.5f, 1, -1});
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int i = 0; i < 3000; ++i) { // clutter: small triangles above the floor
    const glm::vec3 c(0.45f * u(rng), 0.5f + 0.45f * u(rng), -0.5f + 0.45f * u(rng));
    s.triangles.push_back({c, c + 0.02f * glm::vec3(u(rng), u(rng), u(rng)),
                           c + 0.02f * glm::vec3(u(rng), u(rng), u(rng))});
  }
  quad({-1, 1, -1}, {1, 1, -1}, {1, 1, 1}, {-1, 1, 1}); // ceiling: the scene spans [-1, 1]^3
  const CompiledScene cs = SceneCompiler::compile(std::move(s));
  ASSERT_EQ(cs.norm.to_normalised(glm::vec3(0.5f, 0.0f, 0.5f)),
            glm::vec3(0.5f, 0.0f, 0.5f) * cs.norm.scale);
  std::vector<Ray> rays;
  for (int i = 0; i < 20000; ++i) {
    const float k = cs.norm.scale;
    glm::vec3 o(0.4f * u(rng), 0.05f + 0.9f * std::fabs(u(rng)), 0.4f * u(rng));
    glm::vec3 d(u(rng), -std::fabs(u(rng)), u(rng));
    switch (i % 4) {
    case 1: // grazing the floor
      d.y = -1e-3f * std::fabs(u(rng));
      o.y = 0.01f * std::fabs(u(rng));
      break;
    case 2: // starting on the floor plane, leaving it
      o.y = 0.0f;
      d.y = std::fabs(d.y);
      break;
    case 3: // starting on a wall plane
      o.x = 0.5f;
      break;
    default:
      break;
    }
    o *= k;
    rays.push_back(Ray{{o.x, o.y, o.z}, {d.x, d.y, d.z}});
  }
  check_agreement(cs, rays, 0.9999, {16, 128, 512});
}

// Interior views of every bundled scene (issue: kd-tree misses seen from inside a hall): cameras
// at three points inside the scene box, each looking along the six axes and one diagonal with a
// 90-degree field of view; every ray, from every tracer at every grid, agrees with Embree but at
// a triangle edge (the kitchen has 4 such rays in 33,600: Wald's test is not watertight).
TEST(Tracers, AgreeWithEmbreeOnInteriorViewsOfEveryBundledScene) {
  for (const char* name :
       {"cornell_box", "stanford_bunny", "utah_teapot", "bart_kitchen", "bart_robots"}) {
    SCOPED_TRACE(name);
    Scene s = GltfLoader::load_file(std::string(GRUG_SOURCE_DIR) + "/scenes/" + name + ".glb");
    const CompiledScene cs = SceneCompiler::compile(std::move(s));
    const glm::vec3 lo = cs.kd_bounds.lo, hi = cs.kd_bounds.hi;
    std::vector<Ray> rays;
    for (const glm::vec3 f :
         {glm::vec3(0.5f), glm::vec3(0.3f, 0.6f, 0.4f), glm::vec3(0.7f, 0.2f, 0.8f)}) {
      const glm::vec3 p = lo + (hi - lo) * f;
      for (const glm::vec3 dir :
           {glm::vec3(1, 0, 0), glm::vec3(-1, 0, 0), glm::vec3(0, 1, 0.01f),
            glm::vec3(0, -1, 0.01f), glm::vec3(0, 0, 1), glm::vec3(0, 0, -1), glm::vec3(1, 1, 1)}) {
        CameraSpec spec;
        spec.position = p;
        spec.target = p + dir;
        spec.yfov_deg = 90.0f;
        const std::vector<Ray> view = Camera(spec, 40, 40).primary_rays();
        rays.insert(rays.end(), view.begin(), view.end());
      }
    }
    check_agreement(cs, rays, 0.9998, {32, 128, 512});
  }
}

// A flat scene (one floor of tiles; its box has no thickness, so every ray meets it in one
// point) with 2000 exact copies of one tile, in every vertex order: the GrUG loop takes its
// step at that point, the copies are left out of both structures (one leaf triangle, not 2001)
// and the earlier copy answers for them, a tie with Embree's.
TEST(Tracers, AgreeWithEmbreeOnAFlatSceneWithDuplicates) {
  Scene s;
  s.source = "flat floor";
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) {
      const float x0 = -1.0f + 0.25f * static_cast<float>(i),
                  z0 = -1.0f + 0.25f * static_cast<float>(j);
      s.triangles.push_back({glm::vec3(x0, 0, z0), glm::vec3(x0 + 0.25f, 0, z0),
                             glm::vec3(x0 + 0.25f, 0, z0 + 0.25f)});
      s.triangles.push_back({glm::vec3(x0, 0, z0), glm::vec3(x0 + 0.25f, 0, z0 + 0.25f),
                             glm::vec3(x0, 0, z0 + 0.25f)});
    }
  const Triangle tile = s.triangles[0];
  for (int i = 0; i < 2000; ++i)
    s.triangles.push_back(
        {tile[i % 3], tile[(i + 1 + i / 3 % 2) % 3], tile[(i + 2 - i / 3 % 2) % 3]});
  const CompiledScene cs = SceneCompiler::compile(std::move(s));
  EXPECT_EQ(cs.duplicates, 2000u);
  EXPECT_EQ(cs.kd_bounds.lo.y, cs.kd_bounds.hi.y);
  EXPECT_LE(cs.kd_stats.largest_leaf, 8u);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Ray> rays;
  for (int i = 0; i < 20000; ++i) {
    const glm::vec3 o(u(rng), 0.2f + std::fabs(u(rng)), u(rng));
    const glm::vec3 d(u(rng), i % 8 == 0 ? -1e-3f : -std::fabs(u(rng)) - 0.01f, u(rng));
    rays.push_back(Ray{{o.x, o.y, o.z}, {d.x, d.y, d.z}});
  }
  check_agreement(cs, rays, 0.9999, {16, 128, 512});
}

// The bundled objects from the default view at a modest resolution: the BVH baseline, GrUG with
// BVH subtrees, their any-hit queries and C builds, as check_agreement does for every scene (the
// bunny's default view has 3 silhouette-edge rays in 262,144 at 512x512 that Wald's test misses).
TEST(Tracers, AgreeWithEmbreeOnTheBundledObjects) {
  for (const char* name : {"cornell_box", "utah_teapot", "stanford_bunny"}) {
    SCOPED_TRACE(name);
    Scene s = GltfLoader::load_file(std::string(GRUG_SOURCE_DIR) + "/scenes/" + name + ".glb");
    const CompiledScene cs = SceneCompiler::compile(std::move(s));
    const Camera cam(Camera::frame(cs.kd_bounds), 160, 160);
    check_agreement(cs, cam.primary_rays(), 0.9999, {128, 512});
  }
}
