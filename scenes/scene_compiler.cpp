#include "scenes/scene_compiler.h"

#include "scenes/scene_error.h"
#include "scenes/wald_triangle.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <time.h> // clock_gettime (CLOCK_THREAD_CPUTIME_ID)
#include <unordered_set>

namespace scene {

namespace {

template <typename T>
std::shared_ptr<const std::vector<uint8_t>> bytes_of(const std::vector<T>& v) {
  auto out = std::make_shared<std::vector<uint8_t>>(v.size() * sizeof(T));
  if (!v.empty())
    std::memcpy(out->data(), v.data(), out->size());
  return out;
}

/// CPU time of the calling thread (another thread may build a GrUG structure meanwhile).
double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

GrugRegion region(const MemoryImage& img, const char* name) {
  const MemoryRegion* r = img.find(name);
  return GrugRegion{static_cast<uint32_t>(r->base), static_cast<uint32_t>(r->size)};
}

/// cs.excluded: the degenerate triangles and every exact duplicate of an earlier triangle.
void exclude_duplicates(CompiledScene& cs) {
  using Key = std::array<uint32_t, 9>; // the vertices' bits, the vertices sorted
  struct KeyHash {
    size_t operator()(const Key& k) const {
      uint64_t h = 0xcbf29ce484222325ull; // FNV-1a over the words
      for (uint32_t w : k)
        h = (h ^ w) * 0x100000001b3ull;
      return static_cast<size_t>(h);
    }
  };
  const std::vector<Triangle>& tris = cs.scene.triangles;
  cs.excluded = cs.degenerate;
  cs.duplicates = 0;
  std::unordered_set<Key, KeyHash> seen;
  seen.reserve(tris.size());
  for (size_t i = 0; i < tris.size(); ++i) {
    if (cs.degenerate[i])
      continue;
    std::array<std::array<uint32_t, 3>, 3> v;
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) {
        const float f = tris[i][j][k] + 0.0f; // -0 and +0 alike
        std::memcpy(&v[j][k], &f, sizeof f);
      }
    std::sort(v.begin(), v.end());
    Key key;
    for (int j = 0; j < 3; ++j)
      std::copy(v[j].begin(), v[j].end(), key.begin() + 3 * j);
    if (!seen.insert(key).second) {
      cs.excluded[i] = 1;
      ++cs.duplicates;
    }
  }
}

} // namespace

CompiledScene SceneCompiler::compile(Scene loaded, const KdBuildParams& params) {
  CompiledScene cs = prepare(std::move(loaded));
  build_kd(cs, params);
  return cs;
}

CompiledScene SceneCompiler::prepare(Scene loaded) {
  CompiledScene cs;
  cs.scene = std::move(loaded);
  if (cs.scene.triangles.size() >= GRUG_KD_MAX_CHILD)
    throw SceneError(cs.scene.source + ": too many triangles for 30-bit leaf counts");
  cs.norm = Normaliser::apply(cs.scene);
  cs.wald = WaldTriangle::make_all(cs.scene.triangles, &cs.degenerate);
  if (std::find(cs.degenerate.begin(), cs.degenerate.end(), 0) == cs.degenerate.end())
    throw SceneError(fmt::format("{}: all {} triangles are degenerate (zero area after "
                                 "normalisation): nothing can be hit",
                                 cs.scene.source, cs.scene.triangles.size()));
  exclude_duplicates(cs);
  return cs;
}

void SceneCompiler::build_bvh(CompiledScene& cs, const BvhBuildParams& params) {
  cs.bvh = BvhArrays{};
  cs.bvh_stats = BvhStats{};
  cs.bvh_root = BvhBuilder(cs.scene.triangles, params).build_all(cs.excluded, cs.bvh, cs.bvh_stats);
}

void SceneCompiler::build_kd(CompiledScene& cs, const KdBuildParams& params) {
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = thread_cpu_seconds();
  KdBuilder builder(cs.scene.triangles, params);
  cs.kd_root = builder.build_all(cs.excluded, cs.kd, cs.kd_stats, &cs.kd_bounds);
  cs.kd_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  cs.kd_cpu_seconds = thread_cpu_seconds() - c0;
}

MemoryImage SceneCompiler::memory_image(const CompiledScene& cs, const GrugStructure& grug,
                                        const Camera& camera, uint32_t run_kernel,
                                        const std::vector<uint32_t>& ray_list,
                                        const GrugSecondary* secondary) {
  if (run_kernel > GRUG_RUN_KERNEL_GRUG_BVH)
    throw SceneError(fmt::format("run kernel {} is none of kd-tree ({}), GrUG ({}), BVH ({}) and "
                                 "GrUG with BVH subtrees ({})",
                                 run_kernel, GRUG_RUN_KERNEL_KDTREE, GRUG_RUN_KERNEL_GRUG,
                                 GRUG_RUN_KERNEL_BVH, GRUG_RUN_KERNEL_GRUG_BVH));
  const bool bvh_subtrees = grug.subtree == SubtreeKind::BVH;
  if (bvh_subtrees != (run_kernel == GRUG_RUN_KERNEL_GRUG_BVH) && !grug.groups.empty())
    throw SceneError(fmt::format("memory image: run kernel {} with {} subtrees", run_kernel,
                                 bvh_subtrees ? "BVH" : "kd"));
  if (run_kernel == GRUG_RUN_KERNEL_BVH && cs.bvh.nodes.empty())
    throw SceneError("memory image: the BVH kernel without a baseline BVH (build_bvh)");
  const uint64_t pixels = uint64_t{camera.width()} * camera.height();
  MemoryImage img;
  img.add_zero("boot", sizeof(GrugBootDescriptor));
  img.add("triangles", bytes_of(cs.wald));
  img.add("kd_nodes", bytes_of(cs.kd.nodes));
  img.add("kd_indices", bytes_of(cs.kd.indices));
  img.add("bvh_nodes", bytes_of(cs.bvh.nodes)); // empty (no address moves) unless built
  img.add("bvh_indices", bytes_of(cs.bvh.indices));
  img.add("grug_hash", grug.hash);
  img.add("grug_groups", bytes_of(grug.groups));
  if (bvh_subtrees) {
    img.add("grug_nodes", bytes_of(grug.bvh_subtrees.nodes));
    img.add("grug_indices", bytes_of(grug.bvh_subtrees.indices));
  } else {
    img.add("grug_nodes", bytes_of(grug.subtrees.nodes));
    img.add("grug_indices", bytes_of(grug.subtrees.indices));
  }
  img.add_zero("framebuffer", pixels * sizeof(GrugHit));
  img.add_zero("image", pixels * sizeof(uint32_t));
  img.add_zero("ray_stats", pixels * sizeof(GrugRayStats));
  for (uint32_t p : ray_list)
    if (p >= pixels)
      throw SceneError(fmt::format("ray list: pixel {} outside the {}x{} image", p, camera.width(),
                                   camera.height()));
  if (!ray_list.empty())
    img.add("ray_list", bytes_of(ray_list));
  if (secondary) {
    const uint64_t rays = pixels * (secondary->shadow_rays + secondary->ao_rays);
    img.add_zero("secondary", sizeof(GrugSecondary));
    img.add_zero("secondary_hits", rays * sizeof(GrugHit));
    img.add_zero("secondary_stats", rays * sizeof(GrugRayStats));
    GrugSecondary block = *secondary;
    block.hits = region(img, "secondary_hits");
    block.ray_stats = region(img, "secondary_stats");
    auto bytes = std::make_shared<std::vector<uint8_t>>(sizeof block);
    std::memcpy(bytes->data(), &block, sizeof block);
    img.set_data("secondary", bytes);
  }

  GrugBootDescriptor d{};
  d.magic = GRUG_BOOT_MAGIC;
  d.version = GRUG_LAYOUT_VERSION;
  d.descriptor_size = sizeof(GrugBootDescriptor);
  d.triangle_count = static_cast<uint32_t>(cs.wald.size());
  d.triangles = region(img, "triangles");
  d.kd_nodes = region(img, "kd_nodes");
  d.kd_indices = region(img, "kd_indices");
  d.bvh_nodes = region(img, "bvh_nodes");
  d.bvh_indices = region(img, "bvh_indices");
  d.bvh_root = cs.bvh_root;
  d.grug_hash = region(img, "grug_hash");
  d.grug_groups = region(img, "grug_groups");
  d.grug_nodes = region(img, "grug_nodes");
  d.grug_indices = region(img, "grug_indices");
  d.framebuffer = region(img, "framebuffer");
  d.image = region(img, "image");
  d.ray_stats = region(img, "ray_stats");
  d.run_kernel = run_kernel;
  d.ray_count =
      ray_list.empty() ? static_cast<uint32_t>(pixels) : static_cast<uint32_t>(ray_list.size());
  if (!ray_list.empty())
    d.ray_list = region(img, "ray_list");
  if (secondary)
    d.secondary = region(img, "secondary");
  d.kd_root = cs.kd_root;
  d.group_count = static_cast<uint32_t>(grug.groups.size());
  d.grid_log2 = grug.grid_log2;
  d.hash_entry_bytes = grug.entry_bytes;
  d.cell_order = static_cast<uint32_t>(grug.cell_order);
  for (int k = 0; k < 3; ++k) {
    d.scene_lo[k] = cs.kd_bounds.lo[k];
    d.scene_hi[k] = cs.kd_bounds.hi[k];
    d.cam_origin[k] = camera.origin()[k];
    d.cam_corner[k] = camera.corner()[k];
    d.cam_du[k] = camera.du()[k];
    d.cam_dv[k] = camera.dv()[k];
    d.norm_center[k] = cs.norm.center[k];
  }
  d.norm_scale = cs.norm.scale;
  d.image_width = camera.width();
  d.image_height = camera.height();
  auto boot = std::make_shared<std::vector<uint8_t>>(sizeof d);
  std::memcpy(boot->data(), &d, sizeof d);
  img.set_data("boot", boot);
  return img;
}

} // namespace scene
