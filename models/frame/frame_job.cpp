#include "models/frame/frame_job.h"

#include "models/grug_core/grug_hash.h"
#include "scenes/bvh_tracer.h"
#include "scenes/gltf_loader.h"
#include "scenes/grug_tracer.h"
#include "scenes/kd_tracer.h"
#include "scenes/scene_cache.h"
#include "scenes/scene_error.h"

#include <fmt/format.h>

#include <chrono>
#include <cstring>
#include <future>
#include <stdexcept>
#include <utility>

namespace frame {

namespace {

/// The watchdog's default (run.max_cycles): DEFAULT_MAX_CYCLES_BASE + this per ray.
constexpr uint64_t DEFAULT_MAX_CYCLES_PER_RAY = 20000;
constexpr uint64_t DEFAULT_MAX_CYCLES_BASE = 10000000;

uint32_t float_bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

} // namespace

scene::KdBuildParams kd_params_from(vp::Config& c) {
  scene::KdBuildParams p;
  const auto positive = [&](const char* key, float def, const char* desc) {
    const double v = c.get<double>(key, def, desc);
    if (!(v > 0.0 && v <= 1e6))
      throw vp::ConfigError(
          fmt::format("config key '{}': expected a value in (0, 1e6], got {}", key, v));
    return static_cast<float>(v);
  };
  p.traversal_cost =
      positive("kd.traversal_cost", p.traversal_cost, "SAH cost of one traversal step (K_T)");
  p.intersect_cost =
      positive("kd.intersect_cost", p.intersect_cost, "SAH cost of one ray-triangle test (K_I)");
  p.empty_bonus = positive("kd.empty_bonus", p.empty_bonus,
                           "SAH cost factor of a split with an empty side (1: no bonus)");
  if (p.empty_bonus > 1.0f)
    throw vp::ConfigError(fmt::format(
        "config key 'kd.empty_bonus': expected a value in (0, 1], got {}", p.empty_bonus));
  p.max_depth = c.get<int32_t>("kd.max_depth", p.max_depth,
                               "deepest leaf of a tree; -1: 8 + 1.3 log2 N for N triangles");
  if (p.max_depth < -1 || p.max_depth > 60)
    throw vp::ConfigError(
        fmt::format("config key 'kd.max_depth': expected -1 or 0..60, got {}", p.max_depth));
  return p;
}

FrameSettings FrameSettings::from_config(vp::Config& c) {
  FrameSettings s;
  s.scene = c.get<std::string>("run.scene", "",
                               "glTF scene to render; empty: the built-in default scene "
                               "(the Stanford Bunny)");
  s.kernel = c.get_enum("run.kernel", "grug", {"kdtree", "grug", "bvh", "grug_bvh"},
                        "kdtree: traverse the whole kd-tree from the root (baseline); grug: "
                        "the paper's Algorithm 1 with the GrUG unit; bvh: a SAH BVH from the "
                        "root (second baseline); grug_bvh: Algorithm 1 with a BVH per group");
  s.visible_only =
      c.get_enum("run.rays", "all", {"all", "visible"},
                 "all: one ray per pixel; visible: only the pixels whose primary "
                 "ray hits the scene (Embree), as the paper's figures count") == "visible";
  s.grid = c.get<uint32_t>("run.grid", 512,
                           "GrUG grid size: " + grug::unit_grids_text() + " cells per axis");
  if (!grug::unit_grid_log2(s.grid))
    throw vp::ConfigError(
        fmt::format("config key 'run.grid': expected {}, got {}", grug::unit_grids_text(), s.grid));
  s.cell_order = c.get_enum("run.cell_order", "xmajor", {"xmajor", "morton"},
                            "GrUG hash-table index order (the unit's CONFIG.CELL_ORDER): xmajor, "
                            "the axis indices concatenated (the paper's); morton, their bits "
                            "interleaved, so a cache line holds a cube of cells") == "morton"
                     ? grug::CellOrder::MORTON
                     : grug::CellOrder::XMAJOR;
  s.width = c.get<uint32_t>("run.width", 512, "image width in pixels (one ray per pixel)");
  s.height = c.get<uint32_t>("run.height", 512, "image height in pixels");
  if (s.width == 0 || s.height == 0 || s.width > 4096 || s.height > 4096)
    throw vp::ConfigError(fmt::format(
        "config keys 'run.width'/'run.height': {}x{} is not in 1..4096", s.width, s.height));
  s.agree_threshold = c.get<double>(
      "run.agree_threshold", 0.9999,
      "smallest fraction of rays that must agree with Embree; below it the exit status is 1");
  if (!(s.agree_threshold >= 0.0 && s.agree_threshold <= 1.0))
    throw vp::ConfigError(
        fmt::format("config key 'run.agree_threshold': expected a fraction in [0, 1], got {}",
                    s.agree_threshold));
  s.firmware = c.get<std::string>("run.firmware", "",
                                  "frame firmware ELF (host program + kernels); empty: "
                                  "firmware/frame/frame.elf beside the executable or in "
                                  "../share/grugsim");
  s.views = c.get<std::string>(
      "run.views", "",
      "per-scene default views, a JSON table by scene file name (docs/scene.md); empty: the "
      "built-in scenes/views.json beside the executable or in ../share/grugsim; none: frame "
      "every scene from outside");
  s.kd = kd_params_from(c);
  s.reference = c.get<bool>("run.reference", true,
                            "compare every ray with the native reference tracer of the same "
                            "algorithm (a mismatch makes the exit status 1)");
  s.exr = c.get<bool>("run.exr", false,
                      "also write the per-pixel buffers as OpenEXR: depth.exr (Z: the hit's t, "
                      "inf on a miss), triangle_id.exr (id: UINT, 4294967295 on a miss) and "
                      "work.exr (down_steps, leaves, tests, groups of each pixel's ray)");
  s.heatmaps = c.get<bool>("run.heatmaps", false,
                           "also write heatmaps of each pixel's work as PNG (viridis, 0 to the "
                           "frame's maximum; untraced pixels black): heat_down_steps.png, "
                           "heat_tests.png and, for the GrUG kernel, heat_groups.png");
  s.series_points =
      c.get<uint32_t>("run.series_points", 512, "points of the rays-completed-over-cycles series");
  s.max_cycles = c.get<uint64_t>(
      "run.max_cycles", DEFAULT_MAX_CYCLES_BASE + DEFAULT_MAX_CYCLES_PER_RAY * s.width * s.height,
      "watchdog: stop the frame at this simulated cycle with exit status 3 (0: no limit; "
      "default 10 M + 20 k per ray, over 60x the slowest measured frame)");
  s.scene_cache = c.get<std::string>(
      "run.scene_cache", "",
      "folder of compiled scenes (kd-tree and GrUG structure, one file per scene, kd.* "
      "parameters, grid and cell order; docs/scene.md): a later run of the same scene loads "
      "them instead of building; empty: no cache");
  s.secondary = SecondarySettings::from_config(c);
  return s;
}

void ReferenceCheck::compare(uint32_t ray, const GrugHit& sim, const GrugRayStats& sim_work,
                             const scene::Hit& ref, const scene::TraceCounters& ref_work) {
  ++rays;
  std::string cause;
  if (sim.tri_id != ref.tri)
    cause = "triangle";
  else if (ref.hit() && float_bits(sim.t) != float_bits(ref.t))
    cause = "t";
  else if (sim_work.inner_steps != ref_work.inner_steps || sim_work.leaves != ref_work.leaves ||
           sim_work.tests != ref_work.tests || sim_work.groups != ref_work.groups)
    cause = "work counts";
  if (cause.empty()) {
    ++matched;
    return;
  }
  ++causes[cause];
  if (examples.size() < 20)
    examples.push_back({{"ray", ray},
                        {"cause", cause},
                        {"simulated",
                         {{"tri", sim.tri_id},
                          {"t", sim.t},
                          {"inner_steps", sim_work.inner_steps},
                          {"tests", sim_work.tests},
                          {"groups", sim_work.groups}}},
                        {"reference",
                         {{"tri", ref.tri},
                          {"t", ref.t},
                          {"inner_steps", ref_work.inner_steps},
                          {"tests", ref_work.tests},
                          {"groups", ref_work.groups}}}});
}

FrameJob::FrameJob(const FrameSettings& settings, std::string scene_path, platform::Platform& soc,
                   vp::StatGroup& stats)
    : m_s(settings), m_scene_path(std::move(scene_path)), m_soc(soc), m_stats(stats) {}

FrameJob::~FrameJob() = default;

bool FrameJob::passed() const {
  bool secondary = true;
  for (const SecondaryCheck& k : m_sec)
    secondary = secondary && k.embree.fraction() >= m_s.agree_threshold &&
                k.reference.matched == k.reference.rays;
  return completed() && m_agree && m_agree->fraction() >= m_s.agree_threshold &&
         (!m_s.reference || m_ref.matched == m_ref.rays) && secondary;
}

void FrameJob::compile(const CameraFn& camera_for) {
  const bool grug_kernel = m_s.grug_kernel();
  scene::GrugParams gp;
  gp.grid = m_s.grid;
  gp.cell_order = m_s.cell_order;
  gp.kd = m_s.kd;
  gp.subtree = m_s.kernel == "grug_bvh" ? scene::SubtreeKind::BVH : scene::SubtreeKind::KD;
  // The cache holds kd-tree subtrees only: with BVH subtrees it keeps the kd-tree alone.
  const bool cache_grug = grug_kernel && gp.subtree == scene::SubtreeKind::KD;
  // The compiled-scene cache (run.scene_cache): a hit replaces loading and both builds.
  const auto t_compile = std::chrono::steady_clock::now();
  std::optional<scene::SceneCache> cache;
  scene::SceneCacheKey cache_key;
  std::optional<scene::CachedScene> cached;
  if (!m_s.scene_cache.empty()) {
    cache.emplace(m_s.scene_cache);
    try {
      if (cache->ok()) {
        cache_key = scene::SceneCache::key(m_scene_path, m_s.kd, cache_grug ? &gp : nullptr);
        cached = cache->load(cache_key, cache_grug);
      }
    } catch (const scene::SceneError& e) {
      // The scene cannot be read (the loader below then says so) or the executable cannot.
      fmt::print(stderr, "grugsim run: warning: running without the scene cache: {}\n", e.what());
      cache.reset();
    }
    if (cache && !cache->ok())
      cache.reset();
  }
  const bool cache_hit = cached.has_value();
  // The GrUG structure needs only the normalised triangles, which the kd-tree build only reads:
  // it builds on a second thread meanwhile (the same structures as one after the other).
  std::future<scene::GrugStructure> grug_build;
  if (cache_hit) {
    m_cs = std::move(cached->cs);
    m_cs.scene.source = m_scene_path; // as the loader names it (the path is not in the key)
    if (cache_grug)
      m_grug = std::move(*cached->grug);
    else if (grug_kernel)
      m_grug = scene::GrugBuilder::build(m_cs.scene.triangles, m_cs.excluded, gp);
    cached.reset();
    fmt::print("scene cache: hit {}\n", cache->path(cache_key));
  } else {
    m_cs = scene::SceneCompiler::prepare(scene::GltfLoader::load_file(m_scene_path));
    if (grug_kernel)
      grug_build = std::async(std::launch::async, [this, &gp] {
        return scene::GrugBuilder::build(m_cs.scene.triangles, m_cs.excluded, gp);
      });
    scene::SceneCompiler::build_kd(m_cs, m_s.kd);
  }
  double compile_seconds = seconds_since(t_compile);
  scene::CameraSpec view;
  const scene::Camera camera = camera_for(m_cs, view);
  // Embree traces every primary ray: the ground truth, and the visible pixels for run.rays.
  m_all_rays = camera.primary_rays();
  m_embree = std::make_unique<scene::EmbreeTracer>(m_cs.scene.triangles);
  m_truth.assign(m_all_rays.size(), scene::Hit{});
  for (size_t i = 0; i < m_all_rays.size(); ++i) {
    m_truth[i] = m_embree->trace(m_all_rays[i]);
    if (!m_s.visible_only || m_truth[i].hit())
      m_traced.push_back(static_cast<uint32_t>(i));
  }
  if (m_traced.empty())
    throw std::runtime_error("run.rays=visible: no primary ray hits the scene");
  uint64_t cache_stores = 0;
  if (!cache_hit) {
    // A miss: wait for the GrUG structure and store the entry (both count as compile time).
    const auto t_wait = std::chrono::steady_clock::now();
    if (grug_kernel)
      m_grug = grug_build.get();
    if (cache) {
      cache_stores = cache->store(cache_key, m_cs, cache_grug ? &m_grug : nullptr);
      if (cache_stores)
        fmt::print("scene cache: miss, stored {}\n", cache->path(cache_key));
      else
        fmt::print("scene cache: miss, not stored\n");
    }
    compile_seconds += seconds_since(t_wait);
  }
  if (!grug_kernel)
    m_grug.hash = std::make_shared<std::vector<uint8_t>>();
  if (m_s.kernel == "bvh")
    scene::SceneCompiler::build_bvh(m_cs);
  if (m_s.secondary.enabled())
    m_block = secondary_block(m_s.secondary, m_cs, view.light);
  m_image.emplace(scene::SceneCompiler::memory_image(
      m_cs, m_grug, camera, m_s.run_kernel(), m_s.visible_only ? m_traced : std::vector<uint32_t>{},
      m_block ? &*m_block : nullptr));

  vp::StatGroup& st_scene = m_stats.child("scene");
  st_scene.counter("triangles", "count", "triangles in the scene") += m_cs.scene.triangles.size();
  st_scene.counter("triangles_duplicate", "count",
                   "exact duplicates of an earlier triangle, left out of both structures") +=
      m_cs.duplicates;
  st_scene.counter("kdtree_depth", "levels", "depth of the baseline kd-tree") +=
      m_cs.kd_stats.depth;
  st_scene.counter("kdtree_largest_leaf", "count",
                   "triangles in the baseline kd-tree's largest leaf") +=
      m_cs.kd_stats.largest_leaf;
  if (m_cs.kd_stats.largest_leaf > 16 * scene::KdStats::LARGE_LEAF)
    fmt::print(stderr,
               "grugsim run: warning: a kd-tree leaf holds {} triangles that no plane separates "
               "(coincident or overlapping triangles, or the depth limit): every ray reaching it "
               "tests them all\n",
               m_cs.kd_stats.largest_leaf);
  st_scene.counter("grug_groups", "count", "GrUG groups at the chosen grid (GrUG kernel)") +=
      m_grug.groups.size();
  st_scene.counter("grug_depth", "levels", "deepest GrUG group subtree (GrUG kernel)") +=
      m_grug.subtree_stats.depth;
  st_scene.counter("image_bytes", "byte", "bytes of the scene's memory image") +=
      m_image->end() - scene::MemoryImage::DEFAULT_BASE;
  st_scene.counter("cache_hits", "count",
                   "1 when the compiled scene came from the scene cache (run.scene_cache)") +=
      cache_hit;
  st_scene.counter("cache_stores", "count",
                   "1 when the compiled scene was stored into the scene cache") += cache_stores;
  st_scene
      .scalar("compile_host_seconds", "s",
              "host time spent obtaining the compiled scene: loading and building (and storing "
              "into the scene cache), or reading it from the cache")
      .set(compile_seconds);
}

void FrameJob::run(std::shared_ptr<const cpu::ElfImage> firmware, const ProgressFn& progress,
                   const FrameLimits& limits) {
  m_out = run_frame(m_soc, *m_image, std::move(firmware), progress, 200000, limits);
  if (m_s.visible_only) {
    std::vector<GrugHit> hits(m_traced.size());
    std::vector<GrugRayStats> work(m_traced.size());
    for (size_t i = 0; i < m_traced.size(); ++i) {
      hits[i] = m_out.hits[m_traced[i]];
      work[i] = m_out.ray_stats[m_traced[i]];
    }
    m_out.hits = std::move(hits);
    m_out.ray_stats = std::move(work);
  }
}

void FrameJob::verify() {
  const bool grug_kernel = m_s.grug_kernel();
  const auto t_ref = std::chrono::steady_clock::now();
  if (m_s.reference) {
    const scene::KdTracer kd(m_cs.kd.nodes, m_cs.kd.indices, m_cs.wald);
    const scene::BvhTracer bvh(m_cs.bvh.nodes, m_cs.bvh.indices, m_cs.wald);
    std::optional<scene::GrugTracer> gt;
    if (grug_kernel)
      gt.emplace(m_grug, m_cs.wald, m_cs.kd_bounds);
    const float* lo = &m_cs.kd_bounds.lo.x;
    const float* hi = &m_cs.kd_bounds.hi.x;
    for (size_t i = 0; i < m_traced.size(); ++i) {
      const scene::Ray& ray = m_all_rays[m_traced[i]];
      scene::TraceCounters c;
      const scene::Hit h = grug_kernel           ? gt->trace(ray, c)
                           : m_s.kernel == "bvh" ? bvh.trace(m_cs.bvh_root, lo, hi, ray, c)
                                                 : kd.trace(m_cs.kd_root, lo, hi, ray, c);
      m_ref.compare(m_traced[i], m_out.hits[i], m_out.ray_stats[i], h, c);
    }
  }
  m_ref_seconds = seconds_since(t_ref);
  m_agree.emplace(m_s.kernel, m_cs.scene.triangles);
  for (size_t i = 0; i < m_traced.size(); ++i) {
    const scene::Hit ours{m_out.hits[i].t, m_out.hits[i].tri_id};
    m_agree->compare(m_traced[i], m_all_rays[m_traced[i]], ours, m_truth[m_traced[i]],
                     m_embree.get());
    m_hit_rays += ours.hit();
    m_work.inner_steps += m_out.ray_stats[i].inner_steps;
    m_work.leaves += m_out.ray_stats[i].leaves;
    m_work.tests += m_out.ray_stats[i].tests;
    m_work.groups += m_out.ray_stats[i].groups;
  }
  if (m_block)
    verify_secondary();
}

void FrameJob::verify_secondary() {
  // Each traced pixel's secondary rays from its simulated primary hit (which matched the
  // reference above), as the kernel made them; the simulated occluder and work against the
  // native query of the same structure, and occlusion against Embree's.
  const GrugSecondary& b = *m_block;
  const uint32_t per = b.shadow_rays + b.ao_rays;
  const bool grug_kernel = m_s.grug_kernel();
  const scene::KdTracer kd(m_cs.kd.nodes, m_cs.kd.indices, m_cs.wald);
  const scene::BvhTracer bvh(m_cs.bvh.nodes, m_cs.bvh.indices, m_cs.wald);
  std::optional<scene::GrugTracer> gt;
  if (grug_kernel)
    gt.emplace(m_grug, m_cs.wald, m_cs.kd_bounds);
  const float* lo = &m_cs.kd_bounds.lo.x;
  const float* hi = &m_cs.kd_bounds.hi.x;
  const size_t outputs = m_out.secondary_hits.size();
  for (size_t i = 0; i < m_traced.size(); ++i) {
    const uint32_t pixel = m_traced[i];
    const GrugHit& primary = m_out.hits[i];
    if (primary.tri_id == GRUG_NO_HIT || primary.tri_id >= m_cs.wald.size())
      continue;
    const std::vector<SecondaryRay> rays =
        secondary_rays(b, m_cs.wald, m_all_rays[pixel], primary, pixel);
    for (uint32_t j = 0; j < per; ++j) {
      const SecondaryRay& r = rays[j];
      SecondaryCheck& k = m_sec[static_cast<size_t>(r.kind)];
      const size_t at = size_t{pixel} * per + j;
      const GrugHit sim = at < outputs ? m_out.secondary_hits[at] : GrugHit{0.0f, 0u};
      const GrugRayStats sim_work = at < outputs ? m_out.secondary_stats[at] : GrugRayStats{};
      scene::TraceCounters c;
      scene::Hit ref;
      if (!r.traced) {
        ++k.not_traced;
        ref.tri = GRUG_NOT_TRACED;
      } else {
        const bool occluded = grug_kernel ? gt->occluded(r.ray, r.t_lo, r.t_hi, c)
                              : m_s.kernel == "bvh"
                                  ? bvh.occluded(m_cs.bvh_root, lo, hi, r.ray, r.t_lo, r.t_hi, c)
                                  : kd.occluded(m_cs.kd_root, lo, hi, r.ray, r.t_lo, r.t_hi, c);
        if (occluded)
          ref = scene::Hit{0.0f, GRUG_OCCLUDED};
        ++k.traced;
        const bool ours = sim.tri_id == GRUG_OCCLUDED;
        k.occluded += ours;
        const scene::Hit embree = m_embree->trace(r.ray, r.t_lo, r.t_hi);
        // Where only ours is occluded, its occluder for the tie rule: the closest hit in the
        // range (the any-hit query does not say which).
        scene::TraceCounters unused;
        const scene::Hit occluder =
            ours && !embree.hit() ? closest_occluder(kd, m_cs.kd_root, m_cs.kd_bounds, r, unused)
                                  : scene::Hit{};
        k.embree.compare(r, ours, occluder, embree);
        k.work.inner_steps += sim_work.inner_steps;
        k.work.leaves += sim_work.leaves;
        k.work.tests += sim_work.tests;
        k.work.groups += sim_work.groups;
      }
      if (m_s.reference)
        k.reference.compare(static_cast<uint32_t>(at), sim, sim_work, ref, c);
    }
  }
}

void FrameJob::report() {
  add_frame_stats(m_soc, m_out, m_stats, m_s.series_points);
  vp::StatGroup& st_trav = m_stats.child("traversal");
  st_trav.counter("down_steps", "step", "kd-tree inner-node visits (down-traversal steps)") +=
      m_work.inner_steps;
  st_trav.counter("leaves", "count", "kd-tree leaves visited") += m_work.leaves;
  st_trav.counter("intersection_tests", "count", "ray-triangle tests") += m_work.tests;
  st_trav.counter("grug_iterations", "count", "GrUG loop iterations (groups visited)") +=
      m_work.groups;
  vp::StatGroup& st_embree = m_stats.child("embree");
  st_embree.scalar("agree_fraction", "fraction", "rays whose answer agrees with Embree")
      .set(m_agree->fraction());
  st_embree.counter("disagree", "ray", "rays that disagree with Embree") +=
      m_agree->rays() - m_agree->agreed();
  st_embree.counter("ties", "ray", "rays agreeing through a tie (coplanar or shared edge)") +=
      m_agree->ties();
  vp::StatGroup& st_ref = m_stats.child("reference");
  st_ref
      .scalar("match_fraction", "fraction",
              "rays whose triangle, t (bit for bit) and work counts equal the native "
              "reference tracer's (1 when not checked)")
      .set(m_ref.fraction());
  st_ref.counter("mismatches", "ray", "rays that differ from the native reference tracer") +=
      m_ref.rays - m_ref.matched;
  st_ref.scalar("host_seconds", "s", "host time of the native reference trace").set(m_ref_seconds);
  if (m_block)
    report_secondary();
}

void FrameJob::report_secondary() {
  vp::StatGroup& sec = m_stats.child("secondary");
  if (m_out.launches.size() > 1) {
    add_instruction_breakdowns(m_out.launches[1], sec, "the secondary pass");
    sec.counter("cycles", "cycle", "kernel cycles of the secondary pass") +=
        m_out.launches[1].cycles;
    add_completion_series(sec.series("completed", "thread",
                                     "pixels whose secondary rays are done by the second pass's "
                                     "kernel cycle (Fig. 7 for secondary rays)",
                                     "cycle"),
                          m_out.launches[1].completions, m_s.series_points);
  }
  for (const RayKind kind : {RayKind::SHADOW, RayKind::AO}) {
    const SecondaryCheck& k = m_sec[static_cast<size_t>(kind)];
    const std::string what = kind == RayKind::SHADOW ? "shadow rays" : "ambient-occlusion rays";
    vp::StatGroup& g = sec.child(kind_name(kind));
    g.counter("rays", "ray", what + " traced") += k.traced;
    if (kind == RayKind::SHADOW)
      g.counter("not_traced", "ray", "shadow rays not traced: the light is behind the surface") +=
          k.not_traced;
    g.counter("occluded", "ray", what + " stopped by an occluder") += k.occluded;
    g.counter("down_steps", "step", "kd-tree inner-node visits of the " + what) +=
        k.work.inner_steps;
    g.counter("leaves", "count", "kd-tree leaves visited by the " + what) += k.work.leaves;
    g.counter("intersection_tests", "count", "ray-triangle tests of the " + what) += k.work.tests;
    g.counter("grug_iterations", "count", "GrUG loop iterations of the " + what) += k.work.groups;
    vp::StatGroup& e = g.child("embree");
    e.scalar("agree_fraction", "fraction", what + " whose occlusion agrees with Embree")
        .set(k.embree.fraction());
    e.counter("disagree", "ray", what + " whose occlusion disagrees with Embree") +=
        k.embree.rays() - k.embree.agreed();
    e.counter("ties", "ray", what + " agreeing through an occluder at an end of the range") +=
        k.embree.ties();
    vp::StatGroup& r = g.child("reference");
    r.scalar("match_fraction", "fraction",
             what + " whose occluder, t (bit for bit) and work counts equal the native "
                    "reference's (1 when not checked)")
        .set(k.reference.fraction());
    r.counter("mismatches", "ray", what + " that differ from the native reference") +=
        k.reference.rays - k.reference.matched;
  }
}

} // namespace frame
