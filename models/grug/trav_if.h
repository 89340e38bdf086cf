#pragma once

// The GrUG unit's request interface: one warp-wide grug.trav from a core's accelerator port.
// Loosely timed, blocking: the caller passes its local time offset and gets back the offset at
// which every lane's result is available (the unit's pipeline, cache and bus timing included).

#include "models/grug_core/grug_isa.h"

#include <systemc>

#include <cstdint>

namespace grug {

/// Most lanes one request can carry (the SIMT warp size is at most this).
constexpr unsigned TRAV_MAX_LANES = 32;

/// A warp-wide grug.trav: per active lane the hart's ray registers and tmin.
struct TravRequest {
  uint32_t active_mask = 0; ///< bit i set: lane i takes part
  uint32_t lane_count = 0;  ///< lanes of the warp, <= TRAV_MAX_LANES; mask bits above are zero
  uint32_t source = 0;      ///< issuing core: stats, traces, and the per-core instance
  RayRegisters ray[TRAV_MAX_LANES] = {};
  float tmin[TRAV_MAX_LANES] = {};
};

/// Per lane: the group record's address (GRUG_INSN_NO_GROUP on a failed lane, 0 for inactive
/// lanes), the cell id hashed, and the lane's HashError bits.
struct TravResponse {
  uint32_t group[TRAV_MAX_LANES] = {};
  uint32_t cell[TRAV_MAX_LANES] = {};
  uint32_t errors[TRAV_MAX_LANES] = {};
};

class TravIf : public virtual sc_core::sc_interface {
public:
  /// Runs `request` issued at sc_time_stamp() + delay; on return, sc_time_stamp() + delay is
  /// when its last lane's result is available. Throws std::invalid_argument on a malformed
  /// request (lane_count above TRAV_MAX_LANES, mask bits beyond lane_count).
  virtual void trav(const TravRequest& request, TravResponse& response,
                    sc_core::sc_time& delay) = 0;
};

} // namespace grug
