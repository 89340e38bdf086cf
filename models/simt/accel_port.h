#pragma once
/// The SIMT core's accelerator port: a custom-0 instruction issued by a warp is handed,
/// once for the whole warp, to the attached unit with every lane's register state.

#include "models/cpu/hart_state.h"
#include "models/cpu/isa.h"

#include <cstdint>
#include <string>

namespace simt {

/// One warp-wide custom-0 instruction.
struct AccelRequest {
  const cpu::Decoded* insn;
  uint32_t pc;
  uint32_t active_mask;  ///< lanes that execute it
  cpu::HartState* lanes; ///< warp_size lane states; the unit reads and writes their registers
  uint32_t lane_count;
  uint32_t core;
  uint32_t warp;
  uint32_t first_slot;        ///< hardware thread slot of lane 0 (core, warp, lane flattened)
  uint64_t cycle = 0;         ///< issue cycle since the launch (timed mode; functional: 0)
  uint64_t result_cycles = 0; ///< out: cycles until every lane's result (0: the latency table's)
};

class AccelPort {
public:
  virtual ~AccelPort() = default;
  /// Executes the instruction for the active lanes. Returns false when the word is not an
  /// instruction of the unit (the warp takes an illegal-instruction fault; `error` says why).
  virtual bool execute(AccelRequest& request, std::string& error) = 0;
};

} // namespace simt
