#include "models/frame/frame_run.h"

#include "firmware/include/platform_map.h"
#include "models/platform/elf_run.h"
#include "tlm/config.h"
#include "tlm/simulate.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <ctime>

namespace frame {

namespace {

template <typename T>
std::vector<T> read_region(platform::Platform& soc, const GrugRegion& r, size_t count) {
  std::vector<T> v(count);
  if (r.base >= PLATFORM_DRAM_BASE && uint64_t{r.size} >= count * sizeof(T) && count)
    soc.dram.read(r.base - PLATFORM_DRAM_BASE, v.data(), count * sizeof(T));
  return v;
}

uint64_t counter_value(const vp::StatGroup& g, const std::string& path) {
  const auto* c = dynamic_cast<const vp::Counter*>(g.find(path));
  return c ? c->value() : 0;
}

} // namespace

std::string function_group(const std::string& function) {
  const auto starts = [&](const char* prefix) { return function.rfind(prefix, 0) == 0; };
  if (starts("trav_") || starts("kd_") || starts("bvh_"))
    return "traversal";
  if (starts("isect_") || starts("wald_"))
    return "intersection";
  if (starts("grugsw_") || starts("grug_"))
    return "grug_software";
  return "other";
}

FrameOutputs run_frame(platform::Platform& soc, const scene::MemoryImage& image,
                       std::shared_ptr<const cpu::ElfImage> firmware, const ProgressFn& progress,
                       uint64_t slice_cycles, const FrameLimits& limits) {
  // The whole image, its zero-filled frame outputs too, must lie in global memory.
  const uint64_t memory_end = PLATFORM_DRAM_BASE + soc.dram.params().size;
  if (image.end() > memory_end) {
    const uint64_t base = image.regions().empty() ? image.end() : image.regions().front().base;
    throw vp::ConfigError(fmt::format(
        "config key 'memory.size_bytes': global memory [{:#x}, {:#x}) ({} bytes) is too small for "
        "the scene's memory image [{:#x}, {:#x}) ({} bytes of scene and frame outputs); it needs "
        "at least {} bytes",
        uint64_t{PLATFORM_DRAM_BASE}, memory_end, soc.dram.params().size, base, image.end(),
        image.end() - base, image.end() - PLATFORM_DRAM_BASE));
  }
  // The scene's bytes are shared with global memory, not copied (the hash table alone is
  // 512 MiB at grid 512): the memory copies a page only when the simulation writes it.
  for (const scene::MemoryRegion& r : image.regions()) {
    if (r.size && r.data && r.data->size() == r.size)
      soc.load_region(r.name, r.base, r.data);
    else if (r.size)
      soc.load_region(r.name, r.base, r.data ? r.data->data() : nullptr, r.size);
  }
  soc.load_host_program(firmware);

  const sc_core::sc_time cycle = soc.params().cycle;
  const auto now_cycles = [&] { return static_cast<uint64_t>(sc_core::sc_time_stamp() / cycle); };
  // sc_stop()'s "simulation stopped by user" note is not news here.
  sc_core::sc_report_handler::set_actions(sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
  FrameOutputs out;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  bool deadlock = false;
  std::optional<cpu::FaultReport> stopped; // by the watchdog or a stop request
  const auto stop_report = [&](const char* kind, std::string detail) {
    cpu::FaultReport f;
    f.kind = kind;
    f.core = soc.host.core_name();
    f.pc = soc.host.hart().pc;
    f.where = firmware->symbolize(f.pc);
    f.detail = fmt::format("{}; simulated cycle {}, {} rays done", detail, now_cycles(),
                           soc.simt.cluster().completions().size());
    return f;
  };
  for (;;) {
    uint64_t slice = std::max<uint64_t>(slice_cycles, 1);
    if (limits.max_cycles) // end the last slice exactly at the limit
      slice = std::min(slice, limits.max_cycles - std::min(limits.max_cycles, now_cycles()));
    vp::simulate(cycle * static_cast<double>(std::max<uint64_t>(slice, 1)));
    if (sc_core::sc_get_status() == sc_core::SC_STOPPED)
      break;
    if (progress)
      progress(soc.simt.cluster().completions().size(), now_cycles());
    if (!sc_core::sc_pending_activity()) {
      deadlock = true;
      break;
    }
    if (limits.max_cycles && now_cycles() >= limits.max_cycles) {
      stopped = stop_report("watchdog", fmt::format("the watchdog run.max_cycles = {} stopped the "
                                                    "frame before the host program exited",
                                                    limits.max_cycles));
      break;
    }
    if (limits.stop_requested)
      if (const std::string why = limits.stop_requested(); !why.empty()) {
        stopped = stop_report("interrupted", "stopped by " + why);
        break;
      }
  }
  out.host_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.cpu_seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  out.cycles = now_cycles();
  soc.uart.flush();
  out.uart_text = soc.uart.output();

  host::HostCore& core = soc.host;
  out.exited = core.stop_reason() == host::HostCore::Stop::EXIT;
  out.exit_code = out.exited ? core.exit_code() : -1;
  out.fault = core.fault_report();
  if (deadlock && !out.fault)
    out.fault = platform::deadlock_report(core, *firmware);
  if (stopped && !out.fault)
    out.fault = stopped;

  GrugBootDescriptor bd{};
  soc.dram.read(PLATFORM_BOOT_DESCRIPTOR - PLATFORM_DRAM_BASE, &bd, sizeof bd);
  const size_t n = size_t{bd.image_width} * bd.image_height;
  out.hits = read_region<GrugHit>(soc, bd.framebuffer, n);
  out.ray_stats = read_region<GrugRayStats>(soc, bd.ray_stats, n);
  out.pixels = read_region<uint32_t>(soc, bd.image, n);
  out.launches = soc.simt.cluster().launches();
  if (!out.launches.empty())
    out.completions = out.launches.front().completions;
  if (bd.secondary.base >= PLATFORM_DRAM_BASE) {
    GrugSecondary sec{};
    soc.dram.read(bd.secondary.base - PLATFORM_DRAM_BASE, &sec, sizeof sec);
    const size_t m = n * (sec.shadow_rays + sec.ao_rays);
    out.secondary_hits = read_region<GrugHit>(soc, sec.hits, m);
    out.secondary_stats = read_region<GrugRayStats>(soc, sec.ray_stats, m);
  }
  return out;
}

void add_instruction_breakdowns(const simt::SimtCluster::LaunchRecord& launch, vp::StatGroup& g,
                                const std::string& what) {
  vp::Breakdown& lane = g.breakdown("lane_instructions", "instructions",
                                    "SIMT lane instructions of " + what +
                                        " per firmware function group (traversal, "
                                        "intersection, grug_software, other)");
  vp::Breakdown& warp =
      g.breakdown("warp_instructions", "instructions",
                  "SIMT warp instructions of " + what + " per firmware function group");
  for (const auto& f : launch.profile) {
    if (!f.warp_instructions)
      continue;
    lane.add(function_group(f.name), f.lane_instructions);
    warp.add(function_group(f.name), f.warp_instructions);
  }
}

void add_completion_series(vp::Series& series, const std::vector<uint64_t>& done, uint32_t points) {
  if (done.empty() || !points)
    return;
  const size_t step = std::max<size_t>(1, (done.size() + points - 1) / points);
  for (size_t k = step - 1; k < done.size(); k += step)
    series.add(static_cast<double>(done[k]), static_cast<double>(k + 1));
  if (done.size() % step)
    series.add(static_cast<double>(done.back()), static_cast<double>(done.size()));
}

void add_frame_stats(platform::Platform& soc, const FrameOutputs& out, vp::StatGroup& stats,
                     uint32_t series_points) {
  // Instructions per function group (from the ELF's function symbols), of the primary pass.
  vp::StatGroup& fw = stats.child("firmware");
  add_instruction_breakdowns(out.launches.empty() ? simt::SimtCluster::LaunchRecord{}
                                                  : out.launches.front(),
                             fw, "the primary pass");

  // The paper's Fig. 10 quantities: bytes read per region and per memory module.
  vp::StatGroup& mem = soc.dram.stats();
  vp::Breakdown& by_region =
      mem.breakdown("bytes_by_region", "byte", "bytes read from each labelled memory region");
  vp::Breakdown& by_module =
      mem.breakdown("bytes_by_module", "byte", "bytes read from each memory module");
  mem.for_each([&](const std::string& path, const vp::Stat& s) {
    const auto* c = dynamic_cast<const vp::Counter*>(&s);
    const std::string tail = ".bytes_read";
    if (!c || path.size() <= tail.size() ||
        path.compare(path.size() - tail.size(), tail.size(), tail))
      return;
    const std::string region_prefix = mem.path() + ".regions.";
    if (path.rfind(region_prefix, 0) == 0)
      by_region.add(
          path.substr(region_prefix.size(), path.size() - tail.size() - region_prefix.size()),
          c->value());
  });
  for (uint32_t m = 0; m < soc.dram.params().modules; ++m)
    by_module.add(fmt::format("module{}", m),
                  counter_value(mem, fmt::format("module{}.bytes_read", m)));

  // Rays completed over kernel cycles (the paper's Fig. 7), at most series_points points.
  vp::StatGroup& rays = stats.child("rays");
  uint64_t hit = 0;
  for (const GrugHit& h : out.hits)
    hit += h.tri_id != GRUG_NO_HIT;
  rays.counter("total", "ray",
               "primary rays traced (every pixel, or the visible ones with run.rays=visible)") +=
      out.hits.size();
  rays.counter("hit", "ray", "rays that hit a triangle") += hit;
  vp::Series& series =
      rays.series("completed", "ray", "rays completed by the kernel cycle (paper Fig. 7)", "cycle");
  add_completion_series(series, out.completions, series_points);

  vp::StatGroup& sim = stats.child("sim");
  sim.counter("cycles", "cycle", "simulated cycles until the host program exited") += out.cycles;
  sim.scalar("host_seconds", "s", "host wall-clock time of the simulation").set(out.host_seconds);
  sim.scalar("cpu_seconds", "s", "host CPU time of the simulation").set(out.cpu_seconds);
  uint64_t lanes = 0; // every launch's
  for (const auto& l : out.launches)
    lanes += l.summary.lane_instructions;
  sim.scalar("lane_instructions_per_second", "instructions/s",
             "simulated SIMT lane instructions per host second")
      .set(out.host_seconds > 0 ? static_cast<double>(lanes) / out.host_seconds : 0.0);
}

} // namespace frame
