/// `grugsim scene FILE`: compile a glTF scene into the kd-tree and GrUG structures, print
/// their figures (paper Table III and Fig. 8) and, with --verify, the agreement of the native
/// reference tracers with Embree on the camera's primary rays.

#include "models/cli/camera_options.h"
#include "models/cli/command.h"
#include "models/grug_core/grug_hash.h"
#include "scenes/agreement.h"
#include "scenes/camera.h"
#include "scenes/embree_tracer.h"
#include "scenes/gltf_loader.h"
#include "scenes/grug_builder.h"
#include "scenes/grug_tracer.h"
#include "scenes/kd_tracer.h"
#include "scenes/scene_compiler.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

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

/// One `grugsim scene` run, a stage per method: the scene and its kd-tree, the kd-tree's check
/// against Embree (--verify), each GrUG grid, then the JSON file and the verdict.
struct SceneJob {
  explicit SceneJob(const SceneOptions& opts) : o(opts) {}

  int run() {
    compile();
    if (o.verify)
      verify_kd();
    const scene::HashEntrySize entry = o.entry == "2"   ? scene::HashEntrySize::TWO
                                       : o.entry == "4" ? scene::HashEntrySize::FOUR
                                                        : scene::HashEntrySize::AUTO;
    for (uint32_t grid : o.grids)
      grug_grid(grid, entry);
    if (o.verify && !o.grids.empty())
      out["verify.grug.agree_fraction"] = worst_grug;

    fmt::print("\n  Table III    triangles {}  kd-tree depth {}", n_tris, cs.kd_stats.depth);
    for (const Row& r : rows)
      fmt::print("  GrUG {} depth {} ({} groups)", r.grid, r.depth, r.groups);
    fmt::print("\n");
    if (!o.json.empty()) {
      std::ofstream f(o.json);
      if (!f)
        throw OutputError(fmt::format("{}: cannot write the JSON file", o.json));
      f << out.dump(2) << "\n";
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
  };
  const SceneOptions& o;
  nlohmann::json out = nlohmann::json::object();
  scene::CompiledScene cs;
  size_t n_tris = 0;
  std::optional<scene::Camera> camera;
  std::vector<scene::Ray> rays;
  std::vector<scene::Hit> reference;
  std::unique_ptr<scene::EmbreeTracer> embree;
  std::vector<std::string> below; // tracers whose agreement is below the threshold
  std::vector<Row> rows;
  double worst_grug = 1.0;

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
    out["file"] = o.file;
    out["triangles"] = n_tris;
    out["triangles_degenerate"] = n_degenerate;
    out["triangles_duplicate"] = cs.duplicates;
    out["normalisation.scale"] = cs.norm.scale;
    out["kdtree.depth"] = cs.kd_stats.depth;
    out["kdtree.nodes"] = cs.kd.nodes.size();
    out["kdtree.leaves"] = cs.kd_stats.leaves;
    out["kdtree.references"] = cs.kd_stats.references;
    out["kdtree.largest_leaf"] = cs.kd_stats.largest_leaf;
    out["kdtree.large_leaves"] = cs.kd_stats.large_leaves;
    out["kdtree.build_seconds"] = cs.kd_seconds;
    out["kdtree.build_cpu_seconds"] = cs.kd_cpu_seconds;
    out["kdtree.memory_bytes"] = cs.kd_memory_bytes();
    out["triangles.memory_bytes"] = cs.triangle_bytes();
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
    out["verify.rays"] = rays.size();
    out["verify.embree_hits"] = hits;
    out["verify.kdtree.agree_fraction"] = agree.fraction();
    if (agree.fraction() < o.agree_threshold)
      below.push_back(fmt::format("the kd-tree {:.4f}%", 100.0 * agree.fraction()));
    out["verify.kdtree.disagree"] = agree.rays() - agree.agreed();
    out["verify.kdtree.ties"] = agree.ties();
    for (const auto& [cause, n] : agree.causes())
      out["verify.kdtree.causes." + cause] = n;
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
    const std::string key = "grug." + std::to_string(grid) + ".";
    out[key + "groups"] = g.groups.size();
    out[key + "empty_groups"] = g.empty_groups;
    out[key + "depth"] = g.subtree_stats.depth;
    out[key + "constrained_depth"] = g.top_depth;
    out[key + "nodes"] = g.subtrees.nodes.size();
    out[key + "references"] = g.subtree_stats.references;
    out[key + "hash_entry_bytes"] = g.entry_bytes;
    out[key + "hash_bytes"] = hash_bytes;
    out[key + "groups_bytes"] = group_bytes;
    out[key + "subtree_bytes"] = tree_bytes;
    out[key + "build_seconds"] = build_s;
    out[key + "build_cpu_seconds"] = build_cpu_s;
    const scene::MemoryImage image = scene::SceneCompiler::memory_image(cs, g, *camera);
    out[key + "image_bytes"] = image.end() - scene::MemoryImage::DEFAULT_BASE;
    if (o.verify) {
      const scene::GrugTracer tracer(g, cs.wald, cs.kd_bounds);
      scene::Agreement agree("grug" + std::to_string(grid), cs.scene.triangles);
      scene::TraceCounters counters;
      const auto t1 = std::chrono::steady_clock::now();
      for (size_t i = 0; i < rays.size(); ++i)
        agree.compare(static_cast<uint32_t>(i), rays[i], tracer.trace(rays[i], counters),
                      reference[i], embree.get());
      fmt::print("  grug {:>3} trace      {:.3f} s, {:.2f} groups, {:.2f} inner steps, {:.2f} "
                 "tests per ray\n",
                 grid, seconds_since(t1), static_cast<double>(counters.groups) / rays.size(),
                 static_cast<double>(counters.inner_steps) / rays.size(),
                 static_cast<double>(counters.tests) / rays.size());
      print_agreement(agree);
      out["verify.grug." + std::to_string(grid) + ".agree_fraction"] = agree.fraction();
      out["verify.grug." + std::to_string(grid) + ".disagree"] = agree.rays() - agree.agreed();
      out["verify.grug." + std::to_string(grid) + ".ties"] = agree.ties();
      for (const auto& [cause, n] : agree.causes())
        out["verify.grug." + std::to_string(grid) + ".causes." + cause] = n;
      worst_grug = std::min(worst_grug, agree.fraction());
      if (agree.fraction() < o.agree_threshold)
        below.push_back(fmt::format("GrUG grid {} {:.4f}%", grid, 100.0 * agree.fraction()));
    }
    rows.push_back(
        {grid, static_cast<uint32_t>(g.groups.size()), g.top_depth, g.subtree_stats.depth});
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
  cmd->add_option("--json", opts->json, "write the figures as flat JSON");
  opts->camera.add_to(*cmd);
  cmd->add_option("--entry", opts->entry,
                  "hash entry size: auto, 2 (error when groups do not fit) or 4")
      ->check(CLI::IsMember({"auto", "2", "4"}));
  cmd->callback([opts, &action] {
    if (opts->grids.empty())
      opts->grids = grug::unit_grids();
    action = [opts] { return run_scene(*opts); };
  });
}

} // namespace cli
