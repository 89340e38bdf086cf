#include "models/simt/simt_params.h"

#include "firmware/include/platform_map.h"

#include <fmt/format.h>

namespace simt {

namespace {

uint32_t get_u32(vp::Config& c, const std::string& key, uint32_t def, const std::string& desc) {
  const uint64_t v = c.get<uint64_t>(key, def, desc);
  if (v > 0xffffffffu)
    throw vp::ConfigError(fmt::format("{}: {} does not fit in 32 bits", key, v));
  return static_cast<uint32_t>(v);
}

} // namespace

SimtParams SimtParams::from_config(vp::Config& c) {
  SimtParams p;
  p.cores = get_u32(c, "simt.cores", p.cores, "SIMT cores in the cluster (paper Table II: 30)");
  p.warps_per_core = get_u32(c, "simt.warps_per_core", p.warps_per_core,
                             "resident warps per SIMT core (round-robin scheduled)");
  p.warp_size = get_u32(c, "simt.warp_size", p.warp_size,
                        "threads per warp, at most 32 (paper Table II: 16)");
  p.lanes = get_u32(c, "simt.lanes", p.lanes,
                    "execution lanes per core; a warp issues over warp_size/lanes cycles (8)");
  p.stack_bytes = get_u32(c, "simt.stack_bytes", p.stack_bytes,
                          "private stack of each thread in bytes (multiple of 16)");
  p.segment_bytes = get_u32(c, "simt.coalesce.segment_bytes", p.segment_bytes,
                            "coalescing segment (power of two): one memory transaction per "
                            "distinct segment per warp instruction");
  p.max_instructions = c.get<uint64_t>(
      "simt.max_instructions", p.max_instructions,
      "warp instructions per kernel launch before it is stopped as runaway; 0: no limit");
  p.slice_instructions = get_u32(
      c, "simt.slice_instructions", p.slice_instructions,
      "functional mode: warp instructions a scheduled warp issues before the scheduler moves "
      "on (1: instruction-level round robin; larger keeps a warp's state in the host cache)");
  p.interleave_cycles = c.get<uint64_t>(
      "simt.interleave_cycles", p.interleave_cycles,
      "timed mode: cycles a core runs past the earliest core's next issue before the next core "
      "runs (1: the cores interleave cycle by cycle, their requests in time order)");
  p.translate = c.get<bool>(
      "simt.translate", p.translate,
      "functional mode: run the warps' sequential runs as x86-64 host code, lane after lane "
      "(the same results and statistics as interpreting them; only on x86-64 Linux hosts)");
  const std::string policy =
      c.get_enum("simt.reconvergence", "ipdom", {"ipdom", "minsp_pc"},
                 "reconvergence policy: ipdom (immediate post-dominator stack) or minsp_pc");
  p.reconvergence = policy == "minsp_pc" ? Reconvergence::MINSP_PC : Reconvergence::IPDOM;
  p.trace_path = c.get<std::string>(
      "simt.trace", p.trace_path,
      "file that receives one line per warp instruction the cluster issues (index, core, warp, "
      "pc, word, disassembly, active lanes, divergence, exits, transactions, timed: cycle) and "
      "per launch, fault and limit stop; empty: none");
  p.stack_base = PLATFORM_SIMT_STACK_BASE;
  p.stack_region = PLATFORM_SIMT_STACK_SIZE;
  p.validate();
  return p;
}

void SimtParams::validate() const {
  const auto fail = [](const char* key, const std::string& why) {
    throw vp::ConfigError(fmt::format("{}: {}", key, why));
  };
  if (cores == 0 || cores > 256)
    fail("simt.cores", fmt::format("{} is outside 1..256", cores));
  if (warps_per_core == 0 || warps_per_core > 256)
    fail("simt.warps_per_core", fmt::format("{} is outside 1..256", warps_per_core));
  if (warp_size == 0 || warp_size > 32)
    fail("simt.warp_size", fmt::format("{} is outside 1..32", warp_size));
  if (lanes == 0 || lanes > warp_size)
    fail("simt.lanes", fmt::format("{} is outside 1..warp_size ({})", lanes, warp_size));
  if (stack_bytes < 64 || stack_bytes % 16)
    fail("simt.stack_bytes", fmt::format("{} is not a multiple of 16 of at least 64", stack_bytes));
  if (uint64_t{stack_bytes} * thread_slots() > stack_region)
    fail("simt.stack_bytes",
         fmt::format("{} bytes x {} thread slots exceed the {:#x}-byte stack region", stack_bytes,
                     thread_slots(), stack_region));
  if (slice_instructions == 0)
    fail("simt.slice_instructions", "must be at least 1");
  if (interleave_cycles == 0)
    fail("simt.interleave_cycles", "must be at least 1");
  if (segment_bytes < 4 || segment_bytes > 4096 || (segment_bytes & (segment_bytes - 1)))
    fail("simt.coalesce.segment_bytes",
         fmt::format("{} is not a power of two in 4..4096", segment_bytes));
}

} // namespace simt
