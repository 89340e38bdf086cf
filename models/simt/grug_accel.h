#pragma once
/// The GrUG unit behind a SIMT core's accelerator port: grug.seto / grug.setd write the
/// issuing lanes' ray registers (per hardware thread slot, next to the lane's f registers);
/// a warp-wide grug.trav sends every active lane's ray and tmin to the unit in one
/// grug::TravRequest and writes each lane's group address to rd (docs/isa.md, GrUG section).

#include "models/grug/trav_if.h"
#include "models/grug_core/grug_isa.h"
#include "models/simt/accel_port.h"

#include <systemc>

#include <cstdint>
#include <string>
#include <vector>

namespace simt {

class GrugAccel final : public AccelPort {
public:
  /// `thread_slots` ray-register sets (cores x warps x warp size); requests go to `unit`;
  /// `cycle` converts the unit's delay into result cycles.
  GrugAccel(uint32_t thread_slots, grug::TravIf& unit,
            const sc_core::sc_time& cycle = sc_core::sc_time(1, sc_core::SC_NS));

  bool execute(AccelRequest& request, std::string& error) override;
  /// Timed mode: a request issued at kernel cycle c reaches the unit at kernel_start + c
  /// cycles (functional mode: at the current simulated time).
  void set_kernel_start(const sc_core::sc_time& start, bool timed) {
    m_kernel_start = start;
    m_timed = timed;
  }

  /// Ray registers of a hardware thread slot (reset: zero).
  const grug::RayRegisters& ray(uint32_t slot) const { return m_rays.at(slot); }
  /// Sum of the unit's latencies of the grug.trav requests (functional mode does not wait).
  const sc_core::sc_time& trav_time() const { return m_trav_time; }
  uint64_t trav_requests() const { return m_trav_requests; }
  void reset();

private:
  grug::TravIf& m_unit;
  sc_core::sc_time m_cycle;
  std::vector<grug::RayRegisters> m_rays;
  grug::TravRequest m_request;
  grug::TravResponse m_response;
  sc_core::sc_time m_trav_time;
  sc_core::sc_time m_kernel_start;
  bool m_timed = false;
  uint64_t m_trav_requests = 0;
};

} // namespace simt
