/// `grugsim scene FILE`: compile a glTF scene into the kd-tree, BVH and GrUG structures (GrUG's
/// group subtrees kd-trees, BVHs or both, --subtree), print their figures (paper Table III and
/// Fig. 8) and, with --verify, the agreement of the native reference tracers with Embree on the
/// camera's primary rays.

#include "models/cli/camera_options.h"
#include "models/cli/command.h"
#include "models/grug_core/grug_hash.h"
#include "scenes/agreement.h"
#include "scenes/bvh_builder.h"
#include "scenes/bvh_tracer.h"
#include "scenes/camera.h"
#include "scenes/embree_tracer.h"
#include "scenes/gltf_loader.h"
#include "scenes/grug_builder.h"
#include "scenes/grug_tracer.h"
#include "scenes/kd_tracer.h"
#include "scenes/scene_compiler.h"
#include "tlm/stats.h"

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace cli {

namespace {

struct SceneOptions {
  std::string file;
  std::vector<uint32_t> grids;
  bool verify = false;
  double agree_threshold = 0.9999; // --verify: below it, exit status 1
  uint32_t width = 512, height = 512;
  std::string json;
  CameraOptions camera;
  std::string entry = "auto";
  std::string subtree = "kd"; // GrUG's group subtrees: kd, bvh or both
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string mib(uint64_t bytes) {
  return fmt::format("{:.2f} MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
}

void print_agreement(const scene::Agreement& a) {
  fmt::print("  verify {:<7} {} of {} rays agree with Embree ({:.4f}%; {} of them by a tie)\n",
             a.name(), a.agreed(), a.rays(), 100.0 * a.fraction(), a.ties());
  for (const auto& [cause, n] : a.causes())
    fmt::print("    {:>7}  {}\n", n, cause);
  for (size_t i = 0; i < a.examples().size() && i < 5; ++i) {
    const scene::Disagreement& d = a.examples()[i];
    auto show = [](const scene::Hit& h) {
      return h.hit() ? fmt::format("tri {} t {:.9g}", h.tri, h.t) : std::string("miss");
    };
    fmt::print("      ray {}: ours {}, embree {} ({})\n", d.ray, show(d.ours), show(d.reference),
               d.cause);
  }
}

/// A tracer's agreement with Embree as statistics of `g`.
void agreement_stats(const scene::Agreement& a, vp::StatGroup& g) {
  g.scalar("agree_fraction", "fraction", "rays agreeing with Embree").set(a.fraction());
  g.counter("disagree", "count", "rays disagreeing with Embree") += a.rays() - a.agreed();
  g.counter("ties", "count",
            "rays that agree only through a tie (another of Embree's hits at the same t)") +=
      a.ties();
  vp::Breakdown& causes = g.breakdown("causes", "count", "disagreeing rays by cause");
  for (const auto& [cause, n] : a.causes())
    causes.add(cause, n);
}

/// One `grugsim scene` run, a stage per method: the scene and its kd-tree, the kd-tree's check
/// against Embree (--verify), each GrUG grid, then the JSON file and the verdict.
struct SceneJob {
  explicit SceneJob(const SceneOptions& opts) : o(opts) {}

  int run() {
    compile();
    compile_bvh();
    if (o.verify) {
      verify_kd();
      verify_bvh();
    }
    const scene::HashEntrySize entry = o.entry == "2"   ? scene::HashEntrySize::TWO
                                       : o.entry == "4" ? scene::HashEntrySize::FOUR
                                                        : scene::HashEntrySize::AUTO;
    const bool kd_groups = o.subtree != "bvh", bvh_groups = o.subtree != "kd";
    for (uint32_t grid : o.grids) {
      if (kd_groups)
        grug_grid(grid, entry);
      if (bvh_groups)
        grug_bvh_grid(grid, entry);
    }
    if (o.verify && kd_groups && !o.grids.empty())
      stats.group("verify.grug")
          .scalar("agree_fraction", "fraction", "lowest agreement with Embree of the grids")
          .set(worst_grug);
    if (o.verify && bvh_groups && !o.grids.empty())
      stats.group("verify.grug_bvh")
          .scalar("agree_fraction", "fraction",
                  "lowest agreement with Embree of the grids (BVH subtrees)")
          .set(worst_grug_bvh);

    fmt::print("\n  Table III    triangles {}  kd-tree depth {}", n_tris, cs.kd_stats.depth);
    for (const Row& r : rows)
      fmt::print("  GrUG{} {} depth {} ({} groups)", r.bvh ? "+BVH" : "", r.grid, r.depth,
                 r.groups);
    fmt::print("\n");
    if (!o.json.empty()) {
      std::ofstream f(o.json);
      if (!f)
        throw OutputError(fmt::format("{}: cannot write the JSON file", o.json));
      f << stats.to_json().dump(2) << "\n";
      f.close(); // a full disk shows only when the buffer is flushed
      if (!f)
        throw OutputError(fmt::format("{}: writing the JSON file failed", o.json));
    }
    if (!below.empty()) {
      std::string list;
      for (const std::string& b : below)
        list += (list.empty() ? "" : ", ") + b;
      std::fflush(stdout); // the figures first, then the verdict
      fmt::print(stderr, "grugsim scene: agreement with Embree below {:.4f}%: {}\n",
                 100.0 * o.agree_threshold, list);
      return STATUS_CHECK_FAILED;
    }
    return STATUS_OK;
  }

  struct Row {
    uint32_t grid, groups, top_depth, depth;
    bool bvh; // BVH group subtrees
  };
  const SceneOptions& o;
  vp::StatGroup stats{""}; // the --json file: the figures with units, as stats.json has them
  scene::CompiledScene cs;
  size_t n_tris = 0;
  std::optional<scene::Camera> camera;
  std::vector<scene::Ray> rays;
  std::vector<scene::Hit> reference;
  std::unique_ptr<scene::EmbreeTracer> embree;
  std::vector<std::string> below; // tracers whose agreement is below the threshold
  std::vector<Row> rows;
  double worst_grug = 1.0;
  double worst_grug_bvh = 1.0;
  scene::BvhArrays bvh; // the BVH baseline
  uint32_t bvh_root = 0;
  scene::BvhStats bvh_stats;

  /// The scene, its normalisation, camera and kd-tree, printed and into `out`.
  void compile() {
    auto t_load = std::chrono::steady_clock::now();
    scene::Scene loaded = scene::GltfLoader::load_file(o.file);
    const double load_s = seconds_since(t_load);
    cs = scene::SceneCompiler::compile(std::move(loaded));
    n_tris = cs.scene.triangles.size();
    size_t n_degenerate = 0;
    for (uint8_t d : cs.degenerate)
      n_degenerate += d;

    scene::CameraSpec spec;
    std::string camera_source;
    camera.emplace(
        o.camera.resolve(cs, o.file, builtin_view_table(), o.width, o.height, spec, camera_source));

    fmt::print("scene {}\n", o.file);
    fmt::print(
        "  triangles          {} ({} degenerate, never hit; {} exact duplicates, left out)\n",
        n_tris, n_degenerate, cs.duplicates);
    fmt::print("  normalisation      center ({:.6g}, {:.6g}, {:.6g}) scale {:.6g} margin {}\n",
               cs.norm.center.x, cs.norm.center.y, cs.norm.center.z, cs.norm.scale, cs.norm.margin);
    fmt::print("  camera             {} eye ({:.4g}, {:.4g}, {:.4g}) fov {:.4g} deg, {}x{}\n",
               camera_source, spec.position.x, spec.position.y, spec.position.z, spec.yfov_deg,
               o.width, o.height);
    fmt::print("  load               {:.3f} s\n", load_s);
    fmt::print("  kd-tree            depth {}, {} nodes ({} inner, {} leaves, {} empty), {} refs, "
               "built in {:.3f} s ({:.3f} s CPU)\n",
               cs.kd_stats.depth, cs.kd.nodes.size(), cs.kd_stats.inner_nodes, cs.kd_stats.leaves,
               cs.kd_stats.empty_leaves, cs.kd_stats.references, cs.kd_seconds, cs.kd_cpu_seconds);
    fmt::print("  kd-tree leaves     largest {} triangles, {} with more than {}\n",
               cs.kd_stats.largest_leaf, cs.kd_stats.large_leaves, scene::KdStats::LARGE_LEAF);
    if (cs.kd_stats.largest_leaf > 16 * scene::KdStats::LARGE_LEAF)
      fmt::print(
          stderr,
          "grugsim scene: warning: a kd-tree leaf holds {} triangles that no plane separates "
          "(coincident or overlapping triangles, or the depth limit): every ray reaching it "
          "tests them all\n",
          cs.kd_stats.largest_leaf);
    fmt::print("  memory kd-tree     {} (nodes+ids) + triangles {} = {}\n",
               mib(cs.kd_memory_bytes()), mib(cs.triangle_bytes()),
               mib(cs.kd_memory_bytes() + cs.triangle_bytes()));
    vp::StatGroup& st_scene = stats.child("scene");
    st_scene.text("file", "", "the glTF file").set(o.file);
    st_scene.counter("triangles", "count", "triangles in the file") += n_tris;
    st_scene.counter("triangles_degenerate", "count", "zero-area triangles, never hit") +=
        n_degenerate;
    st_scene.counter("triangles_duplicate", "count",
                     "exact duplicates of an earlier triangle, left out of both trees") +=
        cs.duplicates;
    st_scene.scalar("normalisation_scale", "ratio", "normalised units per scene unit")
        .set(cs.norm.scale);
    st_scene.counter("triangle_bytes", "byte", "Wald's precomputed triangles in memory") +=
        cs.triangle_bytes();
    vp::StatGroup& st_kd = stats.child("kdtree");
    st_kd.counter("depth", "levels", "depth of the baseline kd-tree") += cs.kd_stats.depth;
    st_kd.counter("nodes", "count", "kd-tree nodes") += cs.kd.nodes.size();
    st_kd.counter("leaves", "count", "kd-tree leaves") += cs.kd_stats.leaves;
    st_kd.counter("references", "count", "triangle references in the leaves") +=
        cs.kd_stats.references;
    st_kd.counter("largest_leaf", "count", "triangles in the largest leaf") +=
        cs.kd_stats.largest_leaf;
    st_kd.counter("large_leaves", "count",
                  fmt::format("leaves with more than {} triangles", scene::KdStats::LARGE_LEAF)) +=
        cs.kd_stats.large_leaves;
    st_kd.scalar("build_seconds", "s", "host wall time of the build").set(cs.kd_seconds);
    st_kd.scalar("build_cpu_seconds", "s", "host CPU time of the build").set(cs.kd_cpu_seconds);
    st_kd.counter("memory_bytes", "byte", "nodes and triangle ids in memory") +=
        cs.kd_memory_bytes();
  }

  /// Embree's answer for every primary ray, and the kd-tree tracer's agreement with it.
  void verify_kd() {
    rays = camera->primary_rays();
    const auto t0 = std::chrono::steady_clock::now();
    embree = std::make_unique<scene::EmbreeTracer>(cs.scene.triangles);
    reference.reserve(rays.size());
    for (const scene::Ray& r : rays)
      reference.push_back(embree->trace(r));
    const double embree_s = seconds_since(t0);
    const scene::KdTracer kd(cs.kd.nodes, cs.kd.indices, cs.wald);
    scene::Agreement agree("kdtree", cs.scene.triangles);
    scene::TraceCounters counters;
    const auto t1 = std::chrono::steady_clock::now();
    uint64_t hits = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
      const scene::Hit h =
          kd.trace(cs.kd_root, &cs.kd_bounds.lo.x, &cs.kd_bounds.hi.x, rays[i], counters);
      hits += reference[i].hit();
      agree.compare(static_cast<uint32_t>(i), rays[i], h, reference[i], embree.get());
    }
    fmt::print("  embree             {} of {} rays hit ({:.3f} s)\n", hits, rays.size(), embree_s);
    fmt::print("  kd trace           {:.3f} s, {:.2f} inner steps, {:.2f} tests per ray\n",
               seconds_since(t1), static_cast<double>(counters.inner_steps) / rays.size(),
               static_cast<double>(counters.tests) / rays.size());
    print_agreement(agree);
    vp::StatGroup& st_verify = stats.child("verify");
    st_verify.counter("rays", "count", "the camera's primary rays") += rays.size();
    st_verify.counter("embree_hits", "count", "rays that hit, by Embree") += hits;
    agreement_stats(agree, st_verify.group("kdtree"));
    if (agree.fraction() < o.agree_threshold)
      below.push_back(fmt::format("the kd-tree {:.4f}%", 100.0 * agree.fraction()));
  }

  /// The BVH baseline over the scene's triangles (those the kd-tree holds), printed and into
  /// `stats`.
  void compile_bvh() {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    scene::BvhBuilder builder(cs.scene.triangles);
    bvh_root = builder.build_all(cs.excluded, bvh, bvh_stats);
    const double build_s = seconds_since(t0);
    const double build_cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    const uint64_t bytes =
        bvh.nodes.size() * sizeof(GrugBvhNode) + bvh.indices.size() * sizeof(uint32_t);
    fmt::print("  bvh                depth {}, {} nodes ({} inner, {} leaves), {} refs, largest "
               "leaf {}, SAH cost {:.1f}, built in {:.3f} s ({:.3f} s CPU)\n",
               bvh_stats.depth, bvh.nodes.size(), bvh_stats.inner_nodes, bvh_stats.leaves,
               bvh_stats.references, bvh_stats.largest_leaf, bvh_stats.sah_cost, build_s,
               build_cpu_s);
    fmt::print("  memory bvh         {} (nodes+ids) + triangles {} = {}\n", mib(bytes),
               mib(cs.triangle_bytes()), mib(bytes + cs.triangle_bytes()));
    vp::StatGroup& st = stats.child("bvh");
    st.counter("depth", "levels", "depth of the BVH baseline") += bvh_stats.depth;
    st.counter("nodes", "count", "BVH nodes") += bvh.nodes.size();
    st.counter("leaves", "count", "BVH leaves") += bvh_stats.leaves;
    st.counter("references", "count", "triangle references in the leaves") += bvh_stats.references;
    st.counter("largest_leaf", "count", "triangles in the largest leaf") += bvh_stats.largest_leaf;
    st.scalar("sah_cost", "cost", "SAH cost of the tree (K_T and K_I units, root area 1)")
        .set(bvh_stats.sah_cost);
    st.scalar("build_seconds", "s", "host wall time of the build").set(build_s);
    st.scalar("build_cpu_seconds", "s", "host CPU time of the build").set(build_cpu_s);
    st.counter("memory_bytes", "byte", "nodes and triangle ids in memory") += bytes;
  }

  /// The BVH tracer's agreement with Embree on the primary rays (after verify_kd).
  void verify_bvh() {
    const scene::BvhTracer tracer(bvh.nodes, bvh.indices, cs.wald);
    scene::Agreement agree("bvh", cs.scene.triangles);
    scene::TraceCounters counters;
    const auto t0 = std::chrono::steady_clock::now();
    for (size_t i = 0; i < rays.size(); ++i)
      agree.compare(
          static_cast<uint32_t>(i), rays[i],
          tracer.trace(bvh_root, &cs.kd_bounds.lo.x, &cs.kd_bounds.hi.x, rays[i], counters),
          reference[i], embree.get());
    fmt::print("  bvh trace          {:.3f} s, {:.2f} inner steps, {:.2f} leaves, {:.2f} tests "
               "per ray\n",
               seconds_since(t0), static_cast<double>(counters.inner_steps) / rays.size(),
               static_cast<double>(counters.leaves) / rays.size(),
               static_cast<double>(counters.tests) / rays.size());
    print_agreement(agree);
    agreement_stats(agree, stats.group("verify.bvh"));
    if (agree.fraction() < o.agree_threshold)
      below.push_back(fmt::format("the BVH {:.4f}%", 100.0 * agree.fraction()));
  }

  /// One GrUG grid: its structure's figures and, with --verify, its tracer's agreement.
  void grug_grid(uint32_t grid, scene::HashEntrySize entry) {
    scene::GrugParams params;
    params.grid = grid;
    params.entry = entry;
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    // One structure alive at a time: a 512 grid hash table alone is up to 512 MiB.
    const scene::GrugStructure g =
        scene::GrugBuilder::build(cs.scene.triangles, cs.excluded, params);
    const double build_s = seconds_since(t0);
    const double build_cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    const uint64_t hash_bytes = g.hash->size();
    const uint64_t group_bytes = g.groups.size() * sizeof(GrugGroup);
    const uint64_t tree_bytes =
        g.subtrees.nodes.size() * sizeof(GrugKdNode) + g.subtrees.indices.size() * sizeof(uint32_t);
    fmt::print("  grug {:>3}           {} groups ({} empty), constrained depth {}, subtree depth "
               "{}, {} nodes, "
               "{} refs, {}-byte entries, built in {:.3f} s ({:.3f} s CPU)\n",
               grid, g.groups.size(), g.empty_groups, g.top_depth, g.subtree_stats.depth,
               g.subtrees.nodes.size(), g.subtree_stats.references, g.entry_bytes, build_s,
               build_cpu_s);
    fmt::print("  memory grug {:>3}    hash {} + groups {} + subtrees {} + triangles {} = {}\n",
               grid, mib(hash_bytes), mib(group_bytes), mib(tree_bytes), mib(cs.triangle_bytes()),
               mib(hash_bytes + group_bytes + tree_bytes + cs.triangle_bytes()));
    vp::StatGroup& st = stats.group("grug." + std::to_string(grid));
    st.counter("groups", "count", "GrUG groups (non-empty hash cells' triangle sets)") +=
        g.groups.size();
    st.counter("empty_groups", "count", "groups without a triangle") += g.empty_groups;
    st.counter("depth", "levels", "deepest group subtree") += g.subtree_stats.depth;
    st.counter("constrained_depth", "levels", "depth of the constrained top tree") += g.top_depth;
    st.counter("nodes", "count", "subtree nodes of all groups") += g.subtrees.nodes.size();
    st.counter("references", "count", "triangle references in the subtrees' leaves") +=
        g.subtree_stats.references;
    st.counter("hash_entry_bytes", "byte", "bytes of one hash-table entry") += g.entry_bytes;
    st.counter("hash_bytes", "byte", "the hash table in memory") += hash_bytes;
    st.counter("groups_bytes", "byte", "the group records in memory") += group_bytes;
    st.counter("subtree_bytes", "byte", "the subtrees' nodes and triangle ids in memory") +=
        tree_bytes;
    st.scalar("build_seconds", "s", "host wall time of the build").set(build_s);
    st.scalar("build_cpu_seconds", "s", "host CPU time of the build").set(build_cpu_s);
    const scene::MemoryImage image = scene::SceneCompiler::memory_image(cs, g, *camera);
    st.counter("image_bytes", "byte", "the scene's whole memory image at this grid") +=
        image.end() - scene::MemoryImage::DEFAULT_BASE;
    if (o.verify)
      worst_grug = std::min(worst_grug, verify_grug(g, "grug", "GrUG", grid));
    rows.push_back(
        {grid, static_cast<uint32_t>(g.groups.size()), g.top_depth, g.subtree_stats.depth, false});
  }

  /// `g`'s tracer (GrUG with either subtree kind) against Embree on the camera's rays, printed
  /// and into verify.`name`.`grid`.*; `label` names it in the verdict. Returns its agreement.
  double verify_grug(const scene::GrugStructure& g, const char* name, const char* label,
                     uint32_t grid) {
    const scene::GrugTracer tracer(g, cs.wald, cs.kd_bounds);
    scene::Agreement agree(name + std::to_string(grid), cs.scene.triangles);
    scene::TraceCounters counters;
    const auto t1 = std::chrono::steady_clock::now();
    for (size_t i = 0; i < rays.size(); ++i)
      agree.compare(static_cast<uint32_t>(i), rays[i], tracer.trace(rays[i], counters),
                    reference[i], embree.get());
    fmt::print("{:<22}{:.3f} s, {:.2f} groups, {:.2f} inner steps, {:.2f} tests per ray\n",
               fmt::format("  {} {:>3} trace", name, grid), seconds_since(t1),
               static_cast<double>(counters.groups) / rays.size(),
               static_cast<double>(counters.inner_steps) / rays.size(),
               static_cast<double>(counters.tests) / rays.size());
    print_agreement(agree);
    agreement_stats(agree, stats.group(fmt::format("verify.{}.{}", name, grid)));
    if (agree.fraction() < o.agree_threshold)
      below.push_back(fmt::format("{} grid {} {:.4f}%", label, grid, 100.0 * agree.fraction()));
    return agree.fraction();
  }

  /// One GrUG grid with a BVH per group (--subtree bvh or both): its figures and, with --verify,
  /// its tracer's agreement.
  void grug_bvh_grid(uint32_t grid, scene::HashEntrySize entry) {
    scene::GrugParams params;
    params.grid = grid;
    params.entry = entry;
    params.subtree = scene::SubtreeKind::BVH;
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    const scene::GrugStructure g =
        scene::GrugBuilder::build(cs.scene.triangles, cs.excluded, params);
    const double build_s = seconds_since(t0);
    const double build_cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    const scene::BvhStats& bs = g.bvh_subtree_stats;
    const uint64_t hash_bytes = g.hash->size();
    const uint64_t group_bytes = g.groups.size() * sizeof(GrugGroup);
    const uint64_t tree_bytes = g.bvh_subtrees.nodes.size() * sizeof(GrugBvhNode) +
                                g.bvh_subtrees.indices.size() * sizeof(uint32_t);
    fmt::print("  grug_bvh {:>3}       {} groups ({} empty), constrained depth {}, BVH depth {}, "
               "{} nodes, {} refs, largest leaf {}, {}-byte entries, built in {:.3f} s ({:.3f} s "
               "CPU)\n",
               grid, g.groups.size(), g.empty_groups, g.top_depth, bs.depth,
               g.bvh_subtrees.nodes.size(), bs.references, bs.largest_leaf, g.entry_bytes, build_s,
               build_cpu_s);
    fmt::print("  memory grug_bvh {:>3} hash {} + groups {} + subtrees {} + triangles {} = {}\n",
               grid, mib(hash_bytes), mib(group_bytes), mib(tree_bytes), mib(cs.triangle_bytes()),
               mib(hash_bytes + group_bytes + tree_bytes + cs.triangle_bytes()));
    vp::StatGroup& st = stats.group("grug_bvh." + std::to_string(grid));
    st.counter("groups", "count", "GrUG groups (non-empty hash cells' triangle sets)") +=
        g.groups.size();
    st.counter("empty_groups", "count", "groups without a triangle") += g.empty_groups;
    st.counter("depth", "levels", "deepest group BVH") += bs.depth;
    st.counter("constrained_depth", "levels", "depth of the constrained top tree") += g.top_depth;
    st.counter("nodes", "count", "BVH nodes of all groups") += g.bvh_subtrees.nodes.size();
    st.counter("leaves", "count", "BVH leaves of all groups") += bs.leaves;
    st.counter("references", "count", "triangle references in the BVHs' leaves") += bs.references;
    st.counter("largest_leaf", "count", "triangles in the largest leaf") += bs.largest_leaf;
    st.counter("hash_entry_bytes", "byte", "bytes of one hash-table entry") += g.entry_bytes;
    st.counter("hash_bytes", "byte", "the hash table in memory") += hash_bytes;
    st.counter("groups_bytes", "byte", "the group records in memory") += group_bytes;
    st.counter("subtree_bytes", "byte", "the BVHs' nodes and triangle ids in memory") += tree_bytes;
    st.scalar("build_seconds", "s", "host wall time of the build").set(build_s);
    st.scalar("build_cpu_seconds", "s", "host CPU time of the build").set(build_cpu_s);
    const scene::MemoryImage image =
        scene::SceneCompiler::memory_image(cs, g, *camera, GRUG_RUN_KERNEL_GRUG_BVH);
    st.counter("image_bytes", "byte", "the scene's whole memory image at this grid (grug_bvh)") +=
        image.end() - scene::MemoryImage::DEFAULT_BASE;
    if (o.verify)
      worst_grug_bvh = std::min(worst_grug_bvh, verify_grug(g, "grug_bvh", "GrUG+BVH", grid));
    rows.push_back({grid, static_cast<uint32_t>(g.groups.size()), g.top_depth, bs.depth, true});
  }
};

int run_scene(const SceneOptions& o) {
  return SceneJob(o).run();
}

} // namespace

void add_scene_command(CLI::App& app, Action& action) {
  auto opts = std::make_shared<SceneOptions>();
  CLI::App* cmd =
      app.add_subcommand("scene", "compile a glTF scene into kd-tree and GrUG memory images");
  cmd->add_option("file", opts->file, "glTF scene (.glb or .gltf)")->required();
  cmd->add_option("--grid", opts->grids,
                  "GrUG grid sizes, the unit's " + grug::unit_grids_text() +
                      " (repeatable or comma list; default all three)")
      ->delimiter(',')
      ->check(CLI::IsMember(grug::unit_grids()));
  cmd->add_flag("--verify", opts->verify,
                "trace the camera's primary rays natively and with Embree");
  cmd->add_option("--agree-threshold", opts->agree_threshold,
                  "--verify: smallest fraction of rays that must agree with Embree for each "
                  "tracer (default 0.9999, as run.agree_threshold); below it the exit status is 1")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--width", opts->width, "image width for --verify")
      ->check(CLI::Range(1u, 16384u));
  cmd->add_option("--height", opts->height, "image height for --verify")
      ->check(CLI::Range(1u, 16384u));
  cmd->add_option("--json", opts->json,
                  "write the figures as statistics with units (stats.json's format)");
  opts->camera.add_to(*cmd);
  cmd->add_option("--entry", opts->entry,
                  "hash entry size: auto, 2 (error when groups do not fit) or 4")
      ->check(CLI::IsMember({"auto", "2", "4"}));
  cmd->add_option("--subtree", opts->subtree,
                  "GrUG group subtrees: kd (the kernels'), bvh (a BVH per group) or both, each "
                  "grid built and verified with each (default kd)")
      ->check(CLI::IsMember({"kd", "bvh", "both"}));
  cmd->callback([opts, &action] {
    if (opts->grids.empty())
      opts->grids = grug::unit_grids();
    action = [opts] { return run_scene(*opts); };
  });
}

} // namespace cli
