/// `grugsim run`: the main job. Compiles the scene, builds the platform with the paper's
/// configuration and loads the scene's memory image into its global memory, traces one
/// primary ray per pixel with the chosen algorithm, checks every ray against Embree, and
/// writes image.png, stats.json, config.json and agreement.json into the output folder.
///
/// Today the rays are traced by the native reference tracer of the chosen algorithm (the
/// arithmetic the firmware kernels share, firmware/include/); running those kernels on the
/// SIMT cluster is the next step (docs/architecture.md, "Status").

#include "models/cli/camera_options.h"
#include "models/cli/command.h"
#include "models/platform/platform.h"
#include "scenes/agreement.h"
#include "scenes/embree_tracer.h"
#include "scenes/gltf_loader.h"
#include "scenes/grug_builder.h"
#include "scenes/grug_tracer.h"
#include "scenes/kd_tracer.h"
#include "scenes/scene_compiler.h"
#include "tlm/config.h"
#include "tlm/stats.h"

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>
#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cli {

namespace {

namespace fs = std::filesystem;

/// The built-in default scene: the paper's Stanford Bunny, copied beside the executable.
constexpr const char* DEFAULT_SCENE = "stanford_bunny.glb";

struct RunOptions {
  std::vector<std::string> config_files;
  std::vector<std::string> sets; ///< --set, applied last
  std::vector<std::string> flag_sets;
  std::string out_dir = "out";
  CameraOptions camera;
};

struct RunSettings {
  std::string scene;
  std::string kernel;
  uint32_t grid;
  uint32_t width, height;
  double agree_threshold;

  static RunSettings from_config(vp::Config& c) {
    RunSettings s;
    s.scene = c.get<std::string>("run.scene", "",
                                 "glTF scene to render; empty: the built-in default scene "
                                 "(the Stanford Bunny)");
    s.kernel = c.get_enum("run.kernel", "grug", {"kdtree", "grug"},
                          "kdtree: traverse the whole kd-tree from the root (baseline); grug: "
                          "the paper's Algorithm 1 with the GrUG unit");
    s.grid = c.get<uint32_t>("run.grid", 512, "GrUG grid size: 128, 256 or 512 cells per axis");
    if (s.grid != 128 && s.grid != 256 && s.grid != 512)
      throw vp::ConfigError(
          fmt::format("config key 'run.grid': expected 128, 256 or 512, got {}", s.grid));
    s.width = c.get<uint32_t>("run.width", 512, "image width in pixels (one ray per pixel)");
    s.height = c.get<uint32_t>("run.height", 512, "image height in pixels");
    if (s.width == 0 || s.height == 0 || s.width > 16384 || s.height > 16384)
      throw vp::ConfigError(fmt::format(
          "config keys 'run.width'/'run.height': {}x{} is not in 1..16384", s.width, s.height));
    s.agree_threshold = c.get<double>(
        "run.agree_threshold", 0.9999,
        "smallest fraction of rays that must agree with Embree; below it the exit status is 1");
    if (!(s.agree_threshold >= 0.0 && s.agree_threshold <= 1.0))
      throw vp::ConfigError(
          fmt::format("config key 'run.agree_threshold': expected a fraction in [0, 1], got {}",
                      s.agree_threshold));
    return s;
  }
};

/// The default scene beside the executable (build/<preset>/scenes/), else in the source tree
/// the executable was built from.
std::string default_scene_path() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = exe.parent_path() / "scenes" / DEFAULT_SCENE;
    if (fs::exists(beside))
      return beside.string();
  }
  throw std::runtime_error(fmt::format("the built-in default scene '{}' is not beside the "
                                       "executable (scenes/); give one with --scene FILE",
                                       DEFAULT_SCENE));
}

/// Terminal progress line: rays done and ETA; silent when stderr is not a terminal.
class Progress {
public:
  Progress(std::string what, uint64_t total)
      : m_what(std::move(what)), m_total(total), m_tty(isatty(fileno(stderr)) != 0),
        m_start(std::chrono::steady_clock::now()) {}
  void update(uint64_t done) {
    if (!m_tty || (done != m_total && done % 4096 != 0))
      return;
    const double s = seconds();
    const double eta = done ? s * static_cast<double>(m_total - done) / done : 0.0;
    fmt::print(stderr, "\r  {:<22} {:>3.0f}%  {} / {} rays  ETA {:.1f} s   ", m_what,
               100.0 * done / m_total, done, m_total, eta);
    if (done == m_total)
      fmt::print(stderr, "\n");
  }
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
  }

private:
  std::string m_what;
  uint64_t m_total;
  bool m_tty;
  std::chrono::steady_clock::time_point m_start;
};

/// Headlight shading of the hit triangle (|cos| between its normal and the ray), a dark
/// gradient where the ray misses; 8-bit sRGB-ish grey.
void shade(const std::vector<scene::Triangle>& tris, const std::vector<scene::Ray>& rays,
           const std::vector<scene::Hit>& hits, uint32_t width, std::vector<uint8_t>& rgb) {
  rgb.assign(rays.size() * 3, 0);
  for (size_t i = 0; i < rays.size(); ++i) {
    float v;
    if (hits[i].hit()) {
      const scene::Triangle& t = tris[hits[i].tri];
      const glm::vec3 n = glm::cross(t[1] - t[0], t[2] - t[0]);
      const glm::vec3 d(rays[i].d[0], rays[i].d[1], rays[i].d[2]);
      const float len = glm::length(n) * glm::length(d);
      const float c = len > 0.0f ? std::fabs(glm::dot(n, d)) / len : 0.0f;
      v = 0.08f + 0.62f * c;
    } else {
      v = 0.05f + 0.10f * static_cast<float>(i / width) / static_cast<float>(rays.size() / width);
    }
    const auto byte = static_cast<uint8_t>(std::lround(255.0f * std::pow(v, 1.0f / 2.2f)));
    rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = byte;
  }
}

void write_png(const fs::path& path, uint32_t width, uint32_t height,
               const std::vector<uint8_t>& rgb) {
  auto out = OIIO::ImageOutput::create(path.string());
  if (!out)
    throw std::runtime_error(fmt::format("{}: cannot create a PNG writer", path.string()));
  const OIIO::ImageSpec spec(static_cast<int>(width), static_cast<int>(height), 3,
                             OIIO::TypeDesc::UINT8);
  if (!out->open(path.string(), spec) || !out->write_image(OIIO::TypeDesc::UINT8, rgb.data()) ||
      !out->close())
    throw std::runtime_error(fmt::format("{}: {}", path.string(), out->geterror()));
}

void write_json(const fs::path& path, const nlohmann::json& j) {
  std::ofstream f(path);
  if (!f)
    throw std::runtime_error(fmt::format("{}: cannot open for writing", path.string()));
  f << j.dump(2) << '\n';
}

int run(RunOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  vp::Config config;
  for (const auto& file : o.config_files)
    config.load_json_file(file);
  for (const auto& set : o.flag_sets)
    config.set_from_string(set);
  for (const auto& set : o.sets)
    config.set_from_string(set);

  const RunSettings s = RunSettings::from_config(config);
  const std::string scene_path = s.scene.empty() ? default_scene_path() : s.scene;
  vp::StatGroup stats("");
  platform::Platform soc("platform", config, stats);
  config.check_unused();

  fs::create_directories(o.out_dir);
  const fs::path out(o.out_dir);
  config.write_effective((out / "config.json").string());

  // Scene compiler: normalise, kd-tree, GrUG for the chosen grid, memory image.
  fmt::print("grugsim run: {} kernel on {}, {}x{} rays\n", s.kernel, scene_path, s.width, s.height);
  scene::CompiledScene cs = scene::SceneCompiler::compile(scene::GltfLoader::load_file(scene_path));
  scene::CameraSpec spec;
  std::string camera_source;
  const scene::Camera camera = o.camera.resolve(cs, s.width, s.height, spec, camera_source);
  scene::GrugParams gp;
  gp.grid = s.grid;
  const scene::GrugStructure grug =
      scene::GrugBuilder::build(cs.scene.triangles, cs.degenerate, gp);
  const scene::MemoryImage image = scene::SceneCompiler::memory_image(cs, grug, camera);
  for (const scene::MemoryRegion& r : image.regions())
    soc.load_region(r.name, r.base, r.data ? r.data->data() : nullptr, r.size);

  vp::StatGroup& st_scene = stats.child("scene");
  st_scene.counter("triangles", "count", "triangles in the scene") += cs.scene.triangles.size();
  st_scene.counter("kdtree_depth", "levels", "depth of the baseline kd-tree") += cs.kd_stats.depth;
  st_scene.counter("grug_groups", "count", "GrUG groups at the chosen grid") += grug.groups.size();
  st_scene.counter("grug_depth", "levels", "deepest GrUG group subtree") +=
      grug.subtree_stats.depth;
  st_scene.counter("image_bytes", "byte", "bytes of the scene's memory image") +=
      image.end() - scene::MemoryImage::DEFAULT_BASE;

  // Trace: the reference tracer of the chosen algorithm, then Embree on every ray.
  const std::vector<scene::Ray> rays = camera.primary_rays();
  std::vector<scene::Hit> hits(rays.size());
  scene::TraceCounters counters;
  Progress progress(s.kernel + " trace", rays.size());
  if (s.kernel == "grug") {
    const scene::GrugTracer tracer(grug, cs.wald);
    for (size_t i = 0; i < rays.size(); ++i) {
      hits[i] = tracer.trace(rays[i], counters);
      progress.update(i + 1);
    }
  } else {
    const scene::KdTracer tracer(cs.kd.nodes, cs.kd.indices, cs.wald);
    for (size_t i = 0; i < rays.size(); ++i) {
      hits[i] = tracer.trace(cs.kd_root, &cs.kd_bounds.lo.x, &cs.kd_bounds.hi.x, rays[i], counters);
      progress.update(i + 1);
    }
  }
  const double trace_s = progress.seconds();

  const scene::EmbreeTracer embree(cs.scene.triangles);
  scene::Agreement agree(s.kernel, cs.scene.triangles);
  uint64_t hit_rays = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    agree.compare(static_cast<uint32_t>(i), rays[i], hits[i], embree.trace(rays[i]), &embree);
    hit_rays += hits[i].hit();
  }

  std::vector<uint8_t> rgb;
  shade(cs.scene.triangles, rays, hits, s.width, rgb);
  write_png(out / "image.png", s.width, s.height, rgb);
  nlohmann::json report = agree.to_json();
  report["scene"] = scene_path;
  report["kernel"] = s.kernel;
  report["tracer"] = "native reference tracer (firmware arithmetic)";
  write_json(out / "agreement.json", report);

  vp::StatGroup& st_trav = stats.child("traversal");
  st_trav.counter("down_steps", "step", "kd-tree inner-node visits (down-traversal steps)") +=
      counters.inner_steps;
  st_trav.counter("leaves", "count", "kd-tree leaves visited") += counters.leaves;
  st_trav.counter("intersection_tests", "count", "ray-triangle tests") += counters.tests;
  st_trav.counter("grug_iterations", "count", "GrUG loop iterations (groups visited)") +=
      counters.groups;
  vp::StatGroup& st_rays = stats.child("rays");
  st_rays.counter("total", "ray", "primary rays traced") += rays.size();
  st_rays.counter("hit", "ray", "rays that hit a triangle") += hit_rays;
  vp::StatGroup& st_embree = stats.child("embree");
  st_embree.scalar("agree_fraction", "fraction", "rays whose answer agrees with Embree")
      .set(agree.fraction());
  st_embree.counter("disagree", "ray", "rays that disagree with Embree") +=
      agree.rays() - agree.agreed();
  st_embree.counter("ties", "ray", "rays agreeing through a tie (coplanar or shared edge)") +=
      agree.ties();
  vp::StatGroup& st_sim = stats.child("sim");
  const double host_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  st_sim.scalar("host_seconds", "s", "host wall-clock time of the whole run").set(host_s);
  st_sim.scalar("trace_seconds", "s", "host wall-clock time of tracing").set(trace_s);
  stats.write_json((out / "stats.json").string());

  // Summary.
  const bool pass = agree.fraction() >= s.agree_threshold;
  fmt::print("\n  {:<28} {}\n", "scene", scene_path);
  fmt::print("  {:<28} {}\n", "triangles", cs.scene.triangles.size());
  fmt::print("  {:<28} {} ({} camera)\n", "kernel", s.kernel, camera_source);
  if (s.kernel == "grug")
    fmt::print("  {:<28} {} ({} groups, subtree depth {})\n", "grid", s.grid, grug.groups.size(),
               grug.subtree_stats.depth);
  fmt::print("  {:<28} {} of {}\n", "rays hit", hit_rays, rays.size());
  fmt::print("  {:<28} {:.2f}\n", "down-traversal steps / ray",
             static_cast<double>(counters.inner_steps) / rays.size());
  fmt::print("  {:<28} {:.2f}\n", "intersection tests / ray",
             static_cast<double>(counters.tests) / rays.size());
  fmt::print("  {:<28} {:.4f}% ({} disagree, {} ties){}\n", "agreement with Embree",
             100.0 * agree.fraction(), agree.rays() - agree.agreed(), agree.ties(),
             pass ? "" : fmt::format("  BELOW THE THRESHOLD {}", s.agree_threshold));
  fmt::print("  {:<28} {:.2f} s\n", "host time", host_s);
  fmt::print("  {:<28} {}/{{image.png, stats.json, config.json, agreement.json}}\n", "wrote",
             o.out_dir);
  fmt::print("  note: rays are traced by the native reference tracer; the SIMT firmware "
             "kernels are not wired yet\n");
  return pass ? 0 : 1;
}

} // namespace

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
  flag("--grid", "run.grid", "GrUG grid size: 128, 256 or 512");
  flag("--mode", "platform.mode", "functional or timed");
  flag("--width", "run.width", "image width");
  flag("--height", "run.height", "image height");
  cmd->add_option("--config", opts->config_files, "JSON configuration file (repeatable)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", opts->sets, "Set a config key: --set memory.latency_cycles=200");
  cmd->add_option("--out", opts->out_dir, "Output folder (default: out)");
  opts->camera.add_to(*cmd);
  cmd->callback([opts, &action] { action = [opts] { return run(*opts); }; });
}

} // namespace cli
