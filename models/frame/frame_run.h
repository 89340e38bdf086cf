#pragma once
/// One frame on the platform (docs/frame.md): the scene's memory image in global memory, the
/// frame firmware (host program + SIMT kernels, firmware/frame/) on the host core, SystemC run
/// until the host program exits, and the kernels' outputs read back: per-ray hits and work
/// counts and the shaded pixels. What `grugsim run`, bench_frame and tests/frame share.

#include "firmware/include/grug_layout.h"
#include "models/cpu/elf_image.h"
#include "models/cpu/fault_report.h"
#include "models/platform/platform.h"
#include "scenes/memory_image.h"
#include "tlm/stats.h"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace frame {

/// Called between simulation slices: rays completed so far and the simulated cycle.
using ProgressFn = std::function<void(uint64_t rays_done, uint64_t cycle)>;

/// When a frame is stopped before the host program exits.
struct FrameLimits {
  /// Watchdog: stop at this simulated cycle (0: no limit); the result's fault is a "watchdog"
  /// report naming the limit and where the host core was.
  uint64_t max_cycles = 0;
  /// Asked between slices; a non-empty answer stops the run with an "interrupted" report
  /// carrying it (e.g. "SIGINT"). Must be cheap (a flag set by a signal handler).
  std::function<std::string()> stop_requested;
};

struct FrameOutputs {
  bool exited = false;                   ///< the host program ended through sim-control or tohost
  int exit_code = -1;                    ///< its exit code (0: the kernel completed)
  std::optional<cpu::FaultReport> fault; ///< why the run stopped when it did not exit
  std::string uart_text;
  uint64_t cycles = 0;                 ///< simulated cycles until the host program exited
  double host_seconds = 0;             ///< wall clock of the simulation
  double cpu_seconds = 0;              ///< process CPU time of the simulation
  std::vector<GrugHit> hits;           ///< framebuffer region, one per pixel
  std::vector<GrugRayStats> ray_stats; ///< ray_stats region
  std::vector<uint32_t> pixels;        ///< image region, RGBA8
  std::vector<uint64_t> completions;   ///< the primary pass: kernel cycle of the k-th completion
  /// Every kernel launch of the frame (the primary pass, then the secondary rays' if any).
  std::vector<simt::SimtCluster::LaunchRecord> launches;
  std::vector<GrugHit> secondary_hits;       ///< secondary_hits region (secondary rays only)
  std::vector<GrugRayStats> secondary_stats; ///< secondary_stats region
};

/// The instruction group of a SIMT firmware function, by name prefix: "trav_"/"kd_"/"bvh_"
/// traversal, "isect_"/"wald_" intersection, "grugsw_"/"grug_" grug_software (the GrUG software
/// part: the scene-box entry, the box read and tmax), anything else "other" (docs/frame.md).
std::string function_group(const std::string& function);

/// Loads `image` (regions of size 0 skipped) and `firmware` into `soc`, runs the simulation
/// until the host program stops, calling `progress` every `slice_cycles` simulated cycles, and
/// reads the outputs back. A fault, an exit with an error code or a deadlock is not an
/// exception: it is in the result, and the outputs hold what the kernels wrote until then.
/// An image that does not fit global memory (memory.size_bytes) is a vp::ConfigError.
/// `limits` stop it early (watchdog, interrupt), with a fault report and the outputs so far.
FrameOutputs run_frame(platform::Platform& soc, const scene::MemoryImage& image,
                       std::shared_ptr<const cpu::ElfImage> firmware, const ProgressFn& progress,
                       uint64_t slice_cycles = 200000, const FrameLimits& limits = {});

/// Lane and warp instructions of one launch per firmware function group (function_group()).
void add_instruction_breakdowns(const simt::SimtCluster::LaunchRecord& launch, vp::StatGroup& g,
                                const std::string& what);

/// Adds `done` (the kernel cycle of each thread's completion, in order) to `series` as (cycle,
/// threads done) at most `points` points, the last one at the last completion.
void add_completion_series(vp::Series& series, const std::vector<uint64_t>& done, uint32_t points);

/// Adds the frame's derived statistics under `stats`: the primary pass's per-group instruction
/// breakdowns (`firmware.lane_instructions`, `firmware.warp_instructions`),
/// `memory.bytes_by_region` and `memory.bytes_by_module` (bytes read) to the memory's group,
/// `rays.total`, `rays.hit`, the completion series `rays.completed` (at most `series_points`
/// points) and `sim.cycles`.
void add_frame_stats(platform::Platform& soc, const FrameOutputs& out, vp::StatGroup& stats,
                     uint32_t series_points = 512);

} // namespace frame
