#pragma once
/// Geometry and behaviour of the SIMT cluster, read from the simt.* configuration keys.

#include "tlm/config.h"

#include <cstdint>
#include <string>

namespace simt {

enum class Reconvergence : uint8_t {
  IPDOM,    ///< stack-based, reconverging at immediate post-dominators (GPGPU-Sim PDOM)
  MINSP_PC, ///< per-lane pcs; run the lanes with the deepest stack, then the lowest pc (Simty)
};

struct SimtParams {
  uint32_t cores = 30;           ///< Table II
  uint32_t warps_per_core = 4;   ///< resident warps per core (not in the paper)
  uint32_t warp_size = 16;       ///< Table II: threads per warp
  uint32_t lanes = 8;            ///< Table II: execution lanes per core
  uint32_t stack_bytes = 16384;  ///< private stack of every thread
  uint32_t segment_bytes = 64;   ///< coalescing segment: one transaction per segment per warp insn
  uint64_t max_instructions = 0; ///< warp instructions per launch; 0: no limit
  uint32_t slice_instructions = 1024; ///< functional mode: instructions a picked warp issues
  /// Timed mode: cycles a core may run ahead of the earliest core before the next one runs.
  uint64_t interleave_cycles = 64;
  /// Functional mode: sequential runs run as host code (RunTranslator), where the host has it.
  bool translate = true;
  bool timed = false; ///< charge issue slots, latencies and a scoreboard per core (CoreTiming)
  Reconvergence reconvergence = Reconvergence::IPDOM;
  /// Warp-instruction trace: one line per issued warp instruction (SimtCluster), and per launch,
  /// fault and limit stop; empty: none.
  std::string trace_path;
  uint32_t stack_base = 0x88000000u; ///< physical local-memory region of the stacks
  uint32_t stack_region = 0x08000000u;

  uint32_t issue_cycles() const { return (warp_size + lanes - 1) / lanes; }
  uint32_t thread_slots() const { return cores * warps_per_core * warp_size; }
  /// Declares and reads the simt.* keys; throws vp::ConfigError naming a key whose value is
  /// out of range or inconsistent with the others.
  static SimtParams from_config(vp::Config& config);
  /// Throws vp::ConfigError when the geometry is inconsistent.
  void validate() const;
};

} // namespace simt
