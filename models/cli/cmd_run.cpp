/// `grugsim run`: the main job. Compiles the scene, builds the platform with the paper's
/// configuration, loads the scene's memory image and the frame firmware (firmware/frame/: the
/// host program and the SIMT kernels), and simulates until the host program exits. The
/// kernels' per-ray results are then checked ray by ray against the native reference tracer
/// of the same algorithm (same triangle, same t bit for bit, same work counts) and against
/// Embree; image.png, stats.json, config.json, agreement.json and reference.json go to the
/// output folder (docs/frame.md).

#include "models/cli/camera_options.h"
#include "models/cli/command.h"
#include "models/cli/data_file.h"
#include "models/cli/heatmap.h"
#include "models/cli/png_writer.h"
#include "models/frame/frame_run.h"
#include "models/grug/grug_hash.h"
#include "models/platform/platform.h"
#include "scenes/agreement.h"
#include "scenes/embree_tracer.h"
#include "scenes/gltf_loader.h"
#include "scenes/grug_builder.h"
#include "scenes/grug_tracer.h"
#include "scenes/kd_tracer.h"
#include "scenes/scene_cache.h"
#include "scenes/scene_compiler.h"
#include "scenes/scene_error.h"
#include "tlm/build_info.h"
#include "tlm/config.h"
#include "tlm/stats.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cli {

namespace {

namespace fs = std::filesystem;

/// The built-in default scene: the paper's Stanford Bunny, copied beside the executable
/// (installed: share/grugsim/scenes).
constexpr const char* DEFAULT_SCENE = "stanford_bunny.glb";

/// The watchdog's default (run.max_cycles): DEFAULT_MAX_CYCLES_BASE + this per ray.
constexpr uint64_t DEFAULT_MAX_CYCLES_PER_RAY = 20000;
constexpr uint64_t DEFAULT_MAX_CYCLES_BASE = 10000000;

/// The signal that asked the frame to stop (SIGINT, SIGTERM), 0 while none has.
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int sig) {
  g_stop_signal = sig;
  std::signal(sig, SIG_DFL); // a second one ends the process at once
}

/// While alive, SIGINT and SIGTERM set g_stop_signal instead of ending the process, so that
/// the frame stops between slices and every output computed so far is written.
class StopSignals {
public:
  StopSignals() {
    m_int = std::signal(SIGINT, on_stop_signal);
    m_term = std::signal(SIGTERM, on_stop_signal);
  }
  ~StopSignals() {
    std::signal(SIGINT, m_int == SIG_ERR ? SIG_DFL : m_int);
    std::signal(SIGTERM, m_term == SIG_ERR ? SIG_DFL : m_term);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

private:
  void (*m_int)(int);
  void (*m_term)(int);
};

struct RunOptions {
  std::vector<std::string> config_files;
  std::vector<std::string> sets; ///< --set, applied last
  std::vector<std::string> flag_sets;
  std::string out_dir = "out";
  CameraOptions camera;
};

/// The kd-tree builder's SAH parameters (kd.*), for the baseline tree and the GrUG builder's
/// constrained tree and group subtrees alike (docs/scene.md).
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

struct RunSettings {
  std::string scene;
  std::string kernel;
  bool visible_only;
  uint32_t grid;
  grug::CellOrder cell_order;
  uint32_t width, height;
  double agree_threshold;
  std::string firmware;
  std::string views;
  scene::KdBuildParams kd;
  bool reference;
  bool exr;      ///< depth.exr, triangle_id.exr, work.exr
  bool heatmaps; ///< heat_*.png
  uint32_t series_points;
  uint64_t max_cycles;
  std::string scene_cache;

  static RunSettings from_config(vp::Config& c) {
    RunSettings s;
    s.scene = c.get<std::string>("run.scene", "",
                                 "glTF scene to render; empty: the built-in default scene "
                                 "(the Stanford Bunny)");
    s.kernel = c.get_enum("run.kernel", "grug", {"kdtree", "grug"},
                          "kdtree: traverse the whole kd-tree from the root (baseline); grug: "
                          "the paper's Algorithm 1 with the GrUG unit");
    s.visible_only =
        c.get_enum("run.rays", "all", {"all", "visible"},
                   "all: one ray per pixel; visible: only the pixels whose primary "
                   "ray hits the scene (Embree), as the paper's figures count") == "visible";
    s.grid = c.get<uint32_t>("run.grid", 512,
                             "GrUG grid size: " + grug::unit_grids_text() + " cells per axis");
    if (!grug::unit_grid_log2(s.grid))
      throw vp::ConfigError(fmt::format("config key 'run.grid': expected {}, got {}",
                                        grug::unit_grids_text(), s.grid));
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
    s.series_points = c.get<uint32_t>("run.series_points", 512,
                                      "points of the rays-completed-over-cycles series");
    s.max_cycles = c.get<uint64_t>(
        "run.max_cycles", DEFAULT_MAX_CYCLES_BASE + DEFAULT_MAX_CYCLES_PER_RAY * s.width * s.height,
        "watchdog: stop the frame at this simulated cycle with exit status 3 (0: no limit; "
        "default 10 M + 20 k per ray, over 60x the slowest measured frame)");
    s.scene_cache = c.get<std::string>(
        "run.scene_cache", "",
        "folder of compiled scenes (kd-tree and GrUG structure, one file per scene, kd.* "
        "parameters, grid and cell order; docs/scene.md): a later run of the same scene loads "
        "them instead of building; empty: no cache");
    return s;
  }
};

/// A file grugsim ships with (data_file.h): beside the executable or in ../share/grugsim.
std::string shipped_file(const fs::path& relative, const char* what, const char* flag) {
  std::string path = data_file(relative);
  if (!path.empty())
    return path;
  throw std::runtime_error(fmt::format("the built-in {} '{}' is neither beside the executable nor "
                                       "in ../share/grugsim; give one with {}",
                                       what, relative.string(), flag));
}

/// Terminal progress line: rays done, simulated cycles and ETA; silent when stderr is not a
/// terminal.
class Progress {
public:
  Progress(std::string what, uint64_t total)
      : m_what(std::move(what)), m_total(total), m_tty(isatty(fileno(stderr)) != 0),
        m_start(std::chrono::steady_clock::now()) {}
  void update(uint64_t done, uint64_t cycles) {
    if (!m_tty)
      return;
    const double s = seconds();
    const double eta = done ? s * static_cast<double>(m_total - std::min(done, m_total)) / done : 0;
    constexpr int BAR = 24;
    const int filled = m_total ? static_cast<int>(BAR * std::min(done, m_total) / m_total) : BAR;
    fmt::print(stderr, "\r  {:<14} [{}{}] {:>3.0f}%  {}/{} rays  {:.3f} Mcycles  ETA {:.0f} s   ",
               m_what, std::string(filled, '#'), std::string(BAR - filled, '.'),
               m_total ? 100.0 * std::min(done, m_total) / m_total : 100.0, done, m_total,
               cycles / 1e6, eta);
    m_shown = true;
  }
  void finish() {
    if (m_shown)
      fmt::print(stderr, "\n");
  }
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
  }

private:
  std::string m_what;
  uint64_t m_total;
  bool m_tty;
  bool m_shown = false;
  std::chrono::steady_clock::time_point m_start;
};

void write_json(const fs::path& path, const nlohmann::json& j) {
  std::ofstream f(path);
  if (!f)
    throw std::runtime_error(
        fmt::format("{}: cannot open for writing: {}", path.string(), std::strerror(errno)));
  f << j.dump(2) << '\n';
  f.close(); // a full disk shows only when the buffer is flushed
  if (!f)
    throw std::runtime_error(fmt::format("{}: write failed", path.string()));
}

/// Writes the run's output files one by one: a file that cannot be written is reported on
/// stderr, naming it, and the others are still written.
class OutputWriter {
public:
  explicit OutputWriter(fs::path dir) : m_dir(std::move(dir)) {}
  template <typename Write>
  void write(const std::string& file, Write&& write) {
    try {
      write(m_dir / file);
      m_written.push_back(file);
    } catch (const std::exception& e) {
      fmt::print(stderr, "grugsim run: error: {} not written: {}\n", (m_dir / file).string(),
                 e.what());
      m_failed.push_back(file);
    }
  }
  const std::vector<std::string>& written() const { return m_written; }
  const std::vector<std::string>& failed() const { return m_failed; }

private:
  fs::path m_dir;
  std::vector<std::string> m_written, m_failed;
};

/// run.exr and run.heatmaps: each pixel's hit and work counts, from the traced rays (`traced`:
/// the pixel of each; the other pixels are misses with no work).
void write_pixel_buffers(OutputWriter& writer, const RunSettings& s,
                         const std::vector<uint32_t>& traced, const frame::FrameOutputs& fo,
                         bool grug_kernel) {
  if (!s.exr && !s.heatmaps)
    return;
  const size_t pixels = size_t{s.width} * s.height;
  constexpr size_t COUNTS = 4; // down_steps, leaves, tests, groups
  std::vector<float> depth(pixels, std::numeric_limits<float>::infinity());
  std::vector<uint32_t> ids(pixels, GRUG_NO_HIT);
  std::vector<float> work(pixels * COUNTS, 0.0f);
  std::vector<uint8_t> is_traced(pixels, 0);
  for (size_t i = 0; i < traced.size() && i < fo.hits.size(); ++i) {
    const size_t px = traced[i];
    is_traced[px] = 1;
    if (fo.hits[i].tri_id != GRUG_NO_HIT) {
      depth[px] = fo.hits[i].t;
      ids[px] = fo.hits[i].tri_id;
    }
    const GrugRayStats& r = fo.ray_stats[i];
    const uint32_t counts[COUNTS] = {r.inner_steps, r.leaves, r.tests, r.groups};
    for (size_t k = 0; k < COUNTS; ++k)
      work[COUNTS * px + k] = static_cast<float>(counts[k]);
  }
  if (s.exr) {
    writer.write("depth.exr", [&](const fs::path& p) {
      write_exr(p.string(), s.width, s.height, {"Z"}, depth);
    });
    writer.write("triangle_id.exr", [&](const fs::path& p) {
      write_exr_uint(p.string(), s.width, s.height, "id", ids);
    });
    writer.write("work.exr", [&](const fs::path& p) {
      write_exr(p.string(), s.width, s.height, {"down_steps", "leaves", "tests", "groups"}, work);
    });
  }
  if (s.heatmaps) {
    const std::pair<const char*, size_t> maps[] = {{"down_steps", 0}, {"tests", 2}, {"groups", 3}};
    for (const auto& [name, k] : maps) {
      if (k == 3 && !grug_kernel)
        continue;
      std::vector<float> v(pixels, std::numeric_limits<float>::quiet_NaN());
      float max = 0.0f;
      for (size_t px = 0; px < pixels; ++px)
        if (is_traced[px]) {
          v[px] = work[COUNTS * px + k];
          max = std::max(max, v[px]);
        }
      writer.write(fmt::format("heat_{}.png", name), [&](const fs::path& p) {
        write_png(p.string(), s.width, s.height, heatmap(v, max));
      });
      fmt::print("  {:<30} 0 to {:.0f} per ray\n", fmt::format("heatmap of {}", name), max);
    }
  }
}

uint32_t float_bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

/// Ray-by-ray comparison of the kernels' results with the native reference tracer.
struct ReferenceCheck {
  uint64_t rays = 0;
  uint64_t matched = 0;
  std::map<std::string, uint64_t> causes;
  nlohmann::json examples = nlohmann::json::array();

  void compare(uint32_t ray, const GrugHit& sim, const GrugRayStats& sim_work,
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
  double fraction() const { return rays ? static_cast<double>(matched) / rays : 1.0; }
};

int run(RunOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  // A signal stops the frame (after its first slice when it comes earlier); the checks and
  // outputs still run. A second one ends the process.
  const StopSignals stop_signals;
  vp::Config config;
  apply_config(config, o.config_files, o.flag_sets, o.sets);

  const RunSettings s = RunSettings::from_config(config);
  const std::string scene_path = s.scene.empty() ? shipped_file(fs::path("scenes") / DEFAULT_SCENE,
                                                                "default scene", "--scene FILE")
                                                 : s.scene;
  const std::string firmware_path = s.firmware.empty()
                                        ? shipped_file(fs::path("firmware") / "frame" / "frame.elf",
                                                       "frame firmware", "--set run.firmware=FILE")
                                        : s.firmware;
  auto firmware = std::make_shared<cpu::ElfImage>(cpu::ElfImage::load_file(firmware_path));
  vp::StatGroup stats("");
  platform::Platform soc("platform", config, stats, o.out_dir);
  config.check_unused();

  fs::create_directories(o.out_dir);
  const fs::path out(o.out_dir);
  OutputWriter writer(out);
  writer.write("config.json",
               [&](const fs::path& p) { config.write_effective(p.string(), vp::provenance()); });

  // Scene compiler: normalise, kd-tree, GrUG for the chosen grid (GrUG kernel only), image.
  const bool grug_kernel = s.kernel == "grug";
  fmt::print("grugsim run: {} kernel on {}, {}x{} rays, {} mode\n", s.kernel, scene_path, s.width,
             s.height, soc.params().timed ? "timed" : "functional");
  scene::GrugParams gp;
  gp.grid = s.grid;
  gp.cell_order = s.cell_order;
  gp.kd = s.kd;
  // The compiled-scene cache (run.scene_cache): a hit replaces loading and both builds.
  const auto t_compile = std::chrono::steady_clock::now();
  std::optional<scene::SceneCache> cache;
  scene::SceneCacheKey cache_key;
  std::optional<scene::CachedScene> cached;
  if (!s.scene_cache.empty()) {
    cache.emplace(s.scene_cache);
    try {
      if (cache->ok()) {
        cache_key = scene::SceneCache::key(scene_path, s.kd, grug_kernel ? &gp : nullptr);
        cached = cache->load(cache_key, grug_kernel);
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
  scene::CompiledScene cs;
  scene::GrugStructure grug;
  // The GrUG structure needs only the normalised triangles, which the kd-tree build only reads:
  // it builds on a second thread meanwhile (the same structures as one after the other).
  std::future<scene::GrugStructure> grug_build;
  if (cache_hit) {
    cs = std::move(cached->cs);
    cs.scene.source = scene_path; // as the loader names it (the path is not in the key)
    if (grug_kernel)
      grug = std::move(*cached->grug);
    cached.reset();
    fmt::print("scene cache: hit {}\n", cache->path(cache_key));
  } else {
    cs = scene::SceneCompiler::prepare(scene::GltfLoader::load_file(scene_path));
    if (grug_kernel)
      grug_build = std::async(std::launch::async, [&cs, &gp] {
        return scene::GrugBuilder::build(cs.scene.triangles, cs.excluded, gp);
      });
    scene::SceneCompiler::build_kd(cs, s.kd);
  }
  double compile_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_compile).count();
  scene::CameraSpec spec;
  std::string camera_source;
  const std::string views = s.views.empty()     ? builtin_view_table()
                            : s.views == "none" ? std::string()
                                                : s.views;
  const scene::Camera camera =
      o.camera.resolve(cs, scene_path, views, s.width, s.height, spec, camera_source);
  // Embree traces every primary ray: the ground truth, and the visible pixels for run.rays.
  const std::vector<scene::Ray> all_rays = camera.primary_rays();
  const scene::EmbreeTracer embree(cs.scene.triangles);
  std::vector<scene::Hit> truth(all_rays.size());
  std::vector<uint32_t> traced; // pixel of each traced ray
  for (size_t i = 0; i < all_rays.size(); ++i) {
    truth[i] = embree.trace(all_rays[i]);
    if (!s.visible_only || truth[i].hit())
      traced.push_back(static_cast<uint32_t>(i));
  }
  if (traced.empty())
    throw std::runtime_error("run.rays=visible: no primary ray hits the scene");
  uint64_t cache_stores = 0;
  if (!cache_hit) {
    // A miss: wait for the GrUG structure and store the entry (both count as compile time).
    const auto t_wait = std::chrono::steady_clock::now();
    if (grug_kernel)
      grug = grug_build.get();
    if (cache) {
      cache_stores = cache->store(cache_key, cs, grug_kernel ? &grug : nullptr);
      if (cache_stores)
        fmt::print("scene cache: miss, stored {}\n", cache->path(cache_key));
      else
        fmt::print("scene cache: miss, not stored\n");
    }
    compile_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_wait).count();
  }
  if (!grug_kernel)
    grug.hash = std::make_shared<std::vector<uint8_t>>();
  const scene::MemoryImage image = scene::SceneCompiler::memory_image(
      cs, grug, camera, grug_kernel ? GRUG_RUN_KERNEL_GRUG : GRUG_RUN_KERNEL_KDTREE,
      s.visible_only ? traced : std::vector<uint32_t>{});

  vp::StatGroup& st_scene = stats.child("scene");
  st_scene.counter("triangles", "count", "triangles in the scene") += cs.scene.triangles.size();
  st_scene.counter("triangles_duplicate", "count",
                   "exact duplicates of an earlier triangle, left out of both structures") +=
      cs.duplicates;
  st_scene.counter("kdtree_depth", "levels", "depth of the baseline kd-tree") += cs.kd_stats.depth;
  st_scene.counter("kdtree_largest_leaf", "count",
                   "triangles in the baseline kd-tree's largest leaf") += cs.kd_stats.largest_leaf;
  if (cs.kd_stats.largest_leaf > 16 * scene::KdStats::LARGE_LEAF)
    fmt::print(stderr,
               "grugsim run: warning: a kd-tree leaf holds {} triangles that no plane separates "
               "(coincident or overlapping triangles, or the depth limit): every ray reaching it "
               "tests them all\n",
               cs.kd_stats.largest_leaf);
  st_scene.counter("grug_groups", "count", "GrUG groups at the chosen grid (GrUG kernel)") +=
      grug.groups.size();
  st_scene.counter("grug_depth", "levels", "deepest GrUG group subtree (GrUG kernel)") +=
      grug.subtree_stats.depth;
  st_scene.counter("image_bytes", "byte", "bytes of the scene's memory image") +=
      image.end() - scene::MemoryImage::DEFAULT_BASE;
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

  // The frame on the platform; its per-ray outputs then keep the traced pixels only.
  Progress progress(s.kernel + " frame", traced.size());
  frame::FrameLimits limits;
  limits.max_cycles = s.max_cycles;
  limits.stop_requested = [] {
    const int sig = g_stop_signal;
    return sig == SIGINT ? std::string("SIGINT") : sig ? std::string("SIGTERM") : std::string();
  };
  frame::FrameOutputs fo = frame::run_frame(
      soc, image, firmware, [&](uint64_t done, uint64_t cycles) { progress.update(done, cycles); },
      200000, limits);
  progress.finish();
  if (s.visible_only) {
    std::vector<GrugHit> hits(traced.size());
    std::vector<GrugRayStats> work(traced.size());
    for (size_t i = 0; i < traced.size(); ++i) {
      hits[i] = fo.hits[traced[i]];
      work[i] = fo.ray_stats[traced[i]];
    }
    fo.hits = std::move(hits);
    fo.ray_stats = std::move(work);
  }
  std::vector<scene::Ray> rays(traced.size());
  for (size_t i = 0; i < traced.size(); ++i)
    rays[i] = all_rays[traced[i]];
  const bool completed = fo.exited && fo.exit_code == 0;
  if (!completed)
    fmt::print(stderr, "grugsim run: the frame did not complete: {}\n",
               fo.fault ? fo.fault->to_string()
                        : fmt::format("the host program exited with code {}", fo.exit_code));

  // Every traced ray: the native reference tracer of the same algorithm, and Embree.
  ReferenceCheck ref;
  const auto t_ref = std::chrono::steady_clock::now();
  if (s.reference) {
    const scene::KdTracer kd(cs.kd.nodes, cs.kd.indices, cs.wald);
    std::optional<scene::GrugTracer> gt;
    if (grug_kernel)
      gt.emplace(grug, cs.wald, cs.kd_bounds);
    for (size_t i = 0; i < rays.size(); ++i) {
      scene::TraceCounters c;
      const scene::Hit h =
          grug_kernel ? gt->trace(rays[i], c)
                      : kd.trace(cs.kd_root, &cs.kd_bounds.lo.x, &cs.kd_bounds.hi.x, rays[i], c);
      ref.compare(traced[i], fo.hits[i], fo.ray_stats[i], h, c);
    }
  }
  const double ref_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_ref).count();
  scene::Agreement agree(s.kernel, cs.scene.triangles);
  uint64_t hit_rays = 0;
  scene::TraceCounters work;
  for (size_t i = 0; i < rays.size(); ++i) {
    const scene::Hit ours{fo.hits[i].t, fo.hits[i].tri_id};
    agree.compare(traced[i], rays[i], ours, truth[traced[i]], &embree);
    hit_rays += ours.hit();
    work.inner_steps += fo.ray_stats[i].inner_steps;
    work.leaves += fo.ray_stats[i].leaves;
    work.tests += fo.ray_stats[i].tests;
    work.groups += fo.ray_stats[i].groups;
  }

  // Outputs: everything computed so far is written, also after a fault.
  writer.write("image.png",
               [&](const fs::path& p) { write_png(p.string(), s.width, s.height, fo.pixels); });
  write_pixel_buffers(writer, s, traced, fo, grug_kernel);
  nlohmann::json report = agree.to_json();
  report["scene"] = scene_path;
  report["kernel"] = s.kernel;
  report["tracer"] = "frame firmware on the SIMT cluster";
  writer.write("agreement.json", [&](const fs::path& p) { write_json(p, report); });
  nlohmann::json refj = {
      {"kernel", s.kernel},      {"checked", s.reference},           {"rays", ref.rays},
      {"matched", ref.matched},  {"match_fraction", ref.fraction()}, {"causes", ref.causes},
      {"examples", ref.examples}};
  writer.write("reference.json", [&](const fs::path& p) { write_json(p, refj); });

  frame::add_frame_stats(soc, fo, stats, s.series_points);
  vp::StatGroup& st_trav = stats.child("traversal");
  st_trav.counter("down_steps", "step", "kd-tree inner-node visits (down-traversal steps)") +=
      work.inner_steps;
  st_trav.counter("leaves", "count", "kd-tree leaves visited") += work.leaves;
  st_trav.counter("intersection_tests", "count", "ray-triangle tests") += work.tests;
  st_trav.counter("grug_iterations", "count", "GrUG loop iterations (groups visited)") +=
      work.groups;
  vp::StatGroup& st_embree = stats.child("embree");
  st_embree.scalar("agree_fraction", "fraction", "rays whose answer agrees with Embree")
      .set(agree.fraction());
  st_embree.counter("disagree", "ray", "rays that disagree with Embree") +=
      agree.rays() - agree.agreed();
  st_embree.counter("ties", "ray", "rays agreeing through a tie (coplanar or shared edge)") +=
      agree.ties();
  vp::StatGroup& st_ref = stats.child("reference");
  st_ref
      .scalar("match_fraction", "fraction",
              "rays whose triangle, t (bit for bit) and work counts equal the native "
              "reference tracer's (1 when not checked)")
      .set(ref.fraction());
  st_ref.counter("mismatches", "ray", "rays that differ from the native reference tracer") +=
      ref.rays - ref.matched;
  st_ref.scalar("host_seconds", "s", "host time of the native reference trace").set(ref_s);
  vp::StatGroup& st_run = stats.child("run");
  st_run.scalar("host_seconds", "s", "host wall-clock time of the whole run")
      .set(std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count());
  vp::StatGroup& st_prov = stats.child("provenance");
  const nlohmann::json prov = vp::provenance();
  st_prov.text("version", "", "grugsim's version (CMake project version)")
      .set(prov["version"].get<std::string>());
  st_prov.text("commit", "", "git commit of the build (git describe --always --dirty), or unknown")
      .set(prov["commit"].get<std::string>());
  st_prov.text("build_type", "", "CMake build type of the simulator")
      .set(prov["build_type"].get<std::string>());
  st_prov.text("binary", "", "path of the simulator's executable")
      .set(prov["binary"].get<std::string>());
  writer.write("stats.json", [&](const fs::path& p) { stats.write_json(p.string()); });

  // Summary.
  const auto stat = [&](const std::string& key) -> double {
    const vp::Stat* st = stats.find(key);
    if (const auto* c = dynamic_cast<const vp::Counter*>(st))
      return static_cast<double>(c->value());
    if (const auto* f = dynamic_cast<const vp::Formula*>(st))
      return f->value();
    if (const auto* sc = dynamic_cast<const vp::Scalar*>(st))
      return sc->value();
    return 0.0;
  };
  const bool pass = completed && agree.fraction() >= s.agree_threshold &&
                    (!s.reference || ref.matched == ref.rays);
  const auto* lanes = dynamic_cast<const vp::Breakdown*>(stats.find("firmware.lane_instructions"));
  fmt::print("\n  {:<30} {}\n", "scene", scene_path);
  fmt::print("  {:<30} {}\n", "triangles", cs.scene.triangles.size());
  fmt::print("  {:<30} {} ({} camera), {} mode\n", "kernel", s.kernel, camera_source,
             soc.params().timed ? "timed" : "functional");
  if (grug_kernel)
    fmt::print("  {:<30} {} ({} groups, subtree depth {})\n", "grid", s.grid, grug.groups.size(),
               grug.subtree_stats.depth);
  fmt::print("  {:<30} {} of {}{}\n", "rays hit", hit_rays, rays.size(),
             s.visible_only ? fmt::format(" (run.rays=visible: the visible rays of {} pixels)",
                                          all_rays.size())
                            : "");
  // Functional mode has no timing: its cycles are the warps' issue slots (docs/simt.md).
  fmt::print("  {:<30} {}{}\n", "simulated cycles", fo.cycles,
             soc.params().timed ? "" : " (functional mode: issue-slot estimate, not timing)");
  fmt::print("  {:<30} {:.0f} ({:.3f} efficiency)\n", "SIMT lane instructions",
             stat("simt.lane_instructions"), stat("simt.efficiency"));
  if (lanes)
    for (const auto& [group, count] : lanes->parts())
      fmt::print("  {:<30} {:.1f}\n", fmt::format("  {} / ray", group),
                 static_cast<double>(count) / rays.size());
  fmt::print("  {:<30} {:.2f}\n", "down-traversal steps / ray",
             static_cast<double>(work.inner_steps) / rays.size());
  fmt::print("  {:<30} {:.2f}\n", "intersection tests / ray",
             static_cast<double>(work.tests) / rays.size());
  if (grug_kernel)
    fmt::print("  {:<30} {:.0f} requests, {:.4f} cache hit rate\n", "GrUG unit",
               stat("grug.requests"), stat("grug.cache.hit_rate"));
  fmt::print("  {:<30} {:.4f}% ({} disagree, {} ties){}\n", "agreement with Embree",
             100.0 * agree.fraction(), agree.rays() - agree.agreed(), agree.ties(),
             agree.fraction() >= s.agree_threshold
                 ? ""
                 : fmt::format("  BELOW THE THRESHOLD {}", s.agree_threshold));
  if (s.reference)
    fmt::print("  {:<30} {:.4f}% ({} differ)\n", "match with native reference",
               100.0 * ref.fraction(), ref.rays - ref.matched);
  fmt::print("  {:<30} {:.2f} s ({:.1f} M lane instructions/s)\n", "host time of the simulation",
             fo.host_seconds, stat("sim.lane_instructions_per_second") / 1e6);
  fmt::print("  {:<30} {}/{{{}}}\n", "wrote", o.out_dir, fmt::join(writer.written(), ", "));
  if (!soc.params().trace_file.empty())
    fmt::print("  {:<30} {}\n", "trace", soc.params().trace_file);
  if (const vp::RegisterLog* log = soc.register_log())
    fmt::print("  {:<30} {}\n", "register log", log->path());
  if (!writer.failed().empty())
    fmt::print(stderr, "grugsim run: error: {} of the outputs not written: {}\n",
               writer.failed().size(), fmt::join(writer.failed(), ", "));
  if (g_stop_signal)
    return 128 + g_stop_signal;
  if (!completed)
    return STATUS_INCOMPLETE;
  return pass && writer.failed().empty() ? STATUS_OK : STATUS_CHECK_FAILED;
}

} // namespace

void declare_run_keys(vp::Config& config) {
  (void)RunSettings::from_config(config);
}

void add_run_command(CLI::App& app, Action& action) {
  auto opts = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand(
      "run", "Render a scene with the kd-tree or GrUG kernel and check every ray against Embree "
             "(with no arguments: the built-in default scene, the paper's configuration)");
  auto flag = [cmd, opts](const std::string& name, const std::string& key,
                          const std::string& help) {
    cmd->add_option_function<std::string>(
        name, [opts, key](const std::string& v) { opts->flag_sets.push_back(key + "=" + v); },
        help + " (config key " + key + ")");
  };
  flag("--scene", "run.scene", "glTF scene (.glb or .gltf)");
  flag("--kernel", "run.kernel", "kdtree or grug");
  flag("--grid", "run.grid", "GrUG grid size: " + grug::unit_grids_text());
  flag("--mode", "platform.mode", "functional or timed");
  flag("--width", "run.width", "image width");
  flag("--height", "run.height", "image height");
  flag("--scene-cache", "run.scene_cache", "compiled-scene cache folder (made if missing)");
  add_gdb_options(*cmd, opts->flag_sets);
  cmd->add_option("--config", opts->config_files, "JSON configuration file (repeatable)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", opts->sets, "Set a config key: --set memory.latency_cycles=200");
  cmd->add_option("--out", opts->out_dir, "Output folder (default: out)");
  opts->camera.add_to(*cmd);
  cmd->callback([opts, &action] { action = [opts] { return run(*opts); }; });
}

} // namespace cli
