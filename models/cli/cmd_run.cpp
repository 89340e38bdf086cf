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
#include "models/frame/frame_job.h"
#include "models/frame/frame_run.h"
#include "models/grug_core/grug_hash.h"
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
void write_pixel_buffers(OutputWriter& writer, const frame::FrameSettings& s,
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

/// image.png, the pixel buffers, agreement.json and reference.json of a verified frame.
void write_outputs(OutputWriter& writer, const frame::FrameJob& job) {
  const frame::FrameSettings& s = job.settings();
  const frame::FrameOutputs& fo = job.outputs();
  writer.write("image.png",
               [&](const fs::path& p) { write_png(p.string(), s.width, s.height, fo.pixels); });
  write_pixel_buffers(writer, s, job.traced(), fo, s.grug_kernel());
  nlohmann::json report = job.agreement().to_json();
  report["scene"] = job.scene_path();
  report["kernel"] = s.kernel;
  report["tracer"] = "frame firmware on the SIMT cluster";
  writer.write("agreement.json", [&](const fs::path& p) { write_json(p, report); });
  const frame::ReferenceCheck& ref = job.reference();
  nlohmann::json refj = {
      {"kernel", s.kernel},      {"checked", s.reference},           {"rays", ref.rays},
      {"matched", ref.matched},  {"match_fraction", ref.fraction()}, {"causes", ref.causes},
      {"examples", ref.examples}};
  writer.write("reference.json", [&](const fs::path& p) { write_json(p, refj); });
}

/// run.host_seconds and the build's provenance.*.
void add_run_stats(vp::StatGroup& stats, std::chrono::steady_clock::time_point t_start) {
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
}

/// The summary's lines of the secondary rays, per kind.
void print_secondary_summary(const frame::FrameJob& job, double cycles) {
  const frame::FrameSettings& s = job.settings();
  std::vector<std::string> rays, embree, reference;
  for (const frame::RayKind kind : {frame::RayKind::SHADOW, frame::RayKind::AO}) {
    const frame::SecondaryCheck& k = job.secondary(kind);
    if (kind == frame::RayKind::SHADOW ? !s.secondary.shadows : s.secondary.ao_rays == 0)
      continue;
    const char* name = frame::kind_name(kind);
    rays.push_back(fmt::format("{} {} ({} occluded{})", name, k.traced, k.occluded,
                               kind == frame::RayKind::SHADOW
                                   ? fmt::format(", {} facing away from the light", k.not_traced)
                                   : ""));
    embree.push_back(fmt::format("{} {:.4f}% ({} disagree, {} ties){}", name,
                                 100.0 * k.embree.fraction(), k.embree.rays() - k.embree.agreed(),
                                 k.embree.ties(),
                                 k.embree.fraction() >= s.agree_threshold ? "" : " BELOW"));
    reference.push_back(fmt::format("{} {:.4f}% ({} differ)", name, 100.0 * k.reference.fraction(),
                                    k.reference.rays - k.reference.matched));
  }
  fmt::print("  {:<30} {}\n", "secondary rays", fmt::join(rays, ", "));
  fmt::print("  {:<30} {:.0f} kernel cycles\n", "secondary pass", cycles);
  fmt::print("  {:<30} {}\n", "  agreement with Embree", fmt::join(embree, ", "));
  if (s.reference)
    fmt::print("  {:<30} {}\n", "  match with native reference", fmt::join(reference, ", "));
}

/// The printed summary of a run.
void print_summary(const frame::FrameJob& job, const vp::StatGroup& stats,
                   const std::string& camera_source, const std::string& out_dir,
                   const OutputWriter& writer) {
  const frame::FrameSettings& s = job.settings();
  const frame::FrameOutputs& fo = job.outputs();
  const platform::PlatformParams& pp = job.platform().params();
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
  const scene::Agreement& agree = job.agreement();
  const frame::ReferenceCheck& ref = job.reference();
  const double rays = static_cast<double>(job.traced().size());
  const auto* lanes = dynamic_cast<const vp::Breakdown*>(stats.find("firmware.lane_instructions"));
  fmt::print("\n  {:<30} {}\n", "scene", job.scene_path());
  fmt::print("  {:<30} {}\n", "triangles", job.compiled().scene.triangles.size());
  fmt::print("  {:<30} {} ({} camera), {} mode\n", "kernel", s.kernel, camera_source,
             pp.timed ? "timed" : "functional");
  if (s.grug_kernel())
    fmt::print("  {:<30} {} ({} groups, subtree depth {})\n", "grid", s.grid,
               job.grug().groups.size(), job.grug().subtree_stats.depth);
  fmt::print("  {:<30} {} of {}{}\n", "rays hit", job.hit_rays(), job.traced().size(),
             s.visible_only
                 ? fmt::format(" (run.rays=visible: the visible rays of {} pixels)", job.pixels())
                 : "");
  // Functional mode has no timing: its cycles are the warps' issue slots (docs/simt.md).
  fmt::print("  {:<30} {}{}\n", "simulated cycles", fo.cycles,
             pp.timed ? "" : " (functional mode: issue-slot estimate, not timing)");
  fmt::print("  {:<30} {:.0f} ({:.3f} efficiency)\n", "SIMT lane instructions",
             stat("simt.lane_instructions"), stat("simt.efficiency"));
  if (lanes)
    for (const auto& [group, count] : lanes->parts())
      fmt::print("  {:<30} {:.1f}\n",
                 fmt::format(s.secondary.enabled() ? "  {} / primary ray" : "  {} / ray", group),
                 static_cast<double>(count) / rays);
  fmt::print("  {:<30} {:.2f}\n", "down-traversal steps / ray",
             static_cast<double>(job.work().inner_steps) / rays);
  fmt::print("  {:<30} {:.2f}\n", "intersection tests / ray",
             static_cast<double>(job.work().tests) / rays);
  if (s.grug_kernel())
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
  if (s.secondary.enabled())
    print_secondary_summary(job, stat("secondary.cycles"));
  fmt::print("  {:<30} {:.2f} s ({:.1f} M lane instructions/s)\n", "host time of the simulation",
             fo.host_seconds, stat("sim.lane_instructions_per_second") / 1e6);
  fmt::print("  {:<30} {}/{{{}}}\n", "wrote", out_dir, fmt::join(writer.written(), ", "));
  if (!pp.trace_file.empty())
    fmt::print("  {:<30} {}\n", "trace", pp.trace_file);
  if (const vp::RegisterLog* log = job.platform().register_log())
    fmt::print("  {:<30} {}\n", "register log", log->path());
}

int run(RunOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  start_loading_image_writers(); // beside the compiler and the frame (png_writer.h)
  // A signal stops the frame (after its first slice when it comes earlier); the checks and
  // outputs still run. A second one ends the process.
  const StopSignals stop_signals;
  vp::Config config;
  apply_config(config, o.config_files, o.flag_sets, o.sets);

  const frame::FrameSettings s = frame::FrameSettings::from_config(config);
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

  fmt::print("grugsim run: {} kernel on {}, {}x{} rays, {} mode\n", s.kernel, scene_path, s.width,
             s.height, soc.params().timed ? "timed" : "functional");
  frame::FrameJob job(s, scene_path, soc, stats);
  std::string camera_source;
  const std::string views = s.views.empty()     ? builtin_view_table()
                            : s.views == "none" ? std::string()
                                                : s.views;
  job.compile([&](const scene::CompiledScene& cs, scene::CameraSpec& spec) {
    return o.camera.resolve(cs, scene_path, views, s.width, s.height, spec, camera_source);
  });

  Progress progress(s.kernel + " frame", job.traced().size());
  frame::FrameLimits limits;
  limits.max_cycles = s.max_cycles;
  limits.stop_requested = [] {
    const int sig = g_stop_signal;
    return sig == SIGINT ? std::string("SIGINT") : sig ? std::string("SIGTERM") : std::string();
  };
  job.run(
      firmware, [&](uint64_t done, uint64_t cycles) { progress.update(done, cycles); }, limits);
  progress.finish();
  const frame::FrameOutputs& fo = job.outputs();
  if (!job.completed())
    fmt::print(stderr, "grugsim run: the frame did not complete: {}\n",
               fo.fault ? fo.fault->to_string()
                        : fmt::format("the host program exited with code {}", fo.exit_code));
  job.verify();

  // Outputs: everything computed so far is written, also after a fault.
  write_outputs(writer, job);
  job.report();
  add_run_stats(stats, t_start);
  writer.write("stats.json", [&](const fs::path& p) { stats.write_json(p.string()); });
  print_summary(job, stats, camera_source, o.out_dir, writer);
  if (!writer.failed().empty())
    fmt::print(stderr, "grugsim run: error: {} of the outputs not written: {}\n",
               writer.failed().size(), fmt::join(writer.failed(), ", "));
  if (g_stop_signal)
    return 128 + g_stop_signal;
  if (!job.completed())
    return STATUS_INCOMPLETE;
  return job.passed() && writer.failed().empty() ? STATUS_OK : STATUS_CHECK_FAILED;
}

} // namespace

void declare_run_keys(vp::Config& config) {
  (void)frame::FrameSettings::from_config(config);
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
