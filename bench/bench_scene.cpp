/// Scene compiler build times: kd-tree, BVH and GrUG 128/256/512 (kd subtrees, then BVH
/// subtrees) for one scene (argument), by default the 871k-triangle Stanford dragon of the shared
/// scenes when it is there. Prints wall-clock and process CPU time (every builder is
/// single-threaded).

#include "scenes/bvh_builder.h"
#include "scenes/gltf_loader.h"
#include "scenes/grug_builder.h"
#include "scenes/scene_compiler.h"
#include "scenes/scene_error.h"

#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>

namespace {

struct Timer {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  std::clock_t cpu = std::clock();
  double wall_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count();
  }
  double cpu_s() const { return static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC; }
};

} // namespace

int main(int argc, char** argv) {
  std::string path = argc > 1 ? argv[1] : "";
#ifdef GRUG_SHARED_SCENES_DIR
  if (path.empty() && std::filesystem::exists(GRUG_SHARED_SCENES_DIR "/stanford_dragon.glb"))
    path = GRUG_SHARED_SCENES_DIR "/stanford_dragon.glb";
#endif
  if (path.empty())
    path = GRUG_SOURCE_DIR "/scenes/bart_kitchen.glb";
  try {
    Timer load;
    scene::Scene s = scene::GltfLoader::load_file(path);
    fmt::print("bench_scene {}: {} triangles, load {:.3f} s\n", path, s.triangles.size(),
               load.wall_s());
    const scene::CompiledScene cs = scene::SceneCompiler::compile(std::move(s));
    fmt::print("  kd-tree     {:8.3f} s wall {:8.3f} s CPU  depth {} nodes {}\n", cs.kd_seconds,
               cs.kd_cpu_seconds, cs.kd_stats.depth, cs.kd.nodes.size());
    {
      Timer t;
      scene::BvhBuilder builder(cs.scene.triangles);
      scene::BvhArrays bvh;
      scene::BvhStats st;
      builder.build_all(cs.excluded, bvh, st);
      fmt::print("  BVH         {:8.3f} s wall {:8.3f} s CPU  depth {} nodes {}\n", t.wall_s(),
                 t.cpu_s(), st.depth, st.nodes);
    }
    for (const scene::SubtreeKind kind : {scene::SubtreeKind::KD, scene::SubtreeKind::BVH})
      for (uint32_t grid : {128u, 256u, 512u}) {
        scene::GrugParams p;
        p.grid = grid;
        p.subtree = kind;
        Timer t;
        const scene::GrugStructure g =
            scene::GrugBuilder::build(cs.scene.triangles, cs.excluded, p);
        const bool bvh = kind == scene::SubtreeKind::BVH;
        fmt::print(
            "  GrUG{} {:3}{}{:8.3f} s wall {:8.3f} s CPU  groups {} subtree depth {} hash {} "
            "MiB\n",
            bvh ? "+BVH" : "", grid, bvh ? "" : "    ", t.wall_s(), t.cpu_s(), g.groups.size(),
            bvh ? g.bvh_subtree_stats.depth : g.subtree_stats.depth, g.hash->size() >> 20);
      }
  } catch (const scene::SceneError& e) {
    fmt::print(stderr, "bench_scene: {}\n", e.what());
    return EXIT_FAILURE;
  }
  return 0;
}
