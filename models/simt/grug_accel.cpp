#include "models/simt/grug_accel.h"

#include <fmt/format.h>

#include <cstring>
#include <stdexcept>

namespace simt {

GrugAccel::GrugAccel(uint32_t thread_slots, grug::TravIf& unit, const sc_core::sc_time& cycle)
    : m_unit(unit), m_cycle(cycle), m_rays(thread_slots, grug::RayRegisters{}) {}

void GrugAccel::reset() {
  std::fill(m_rays.begin(), m_rays.end(), grug::RayRegisters{});
  m_trav_time = sc_core::SC_ZERO_TIME;
  m_trav_requests = 0;
}

bool GrugAccel::execute(AccelRequest& r, std::string& error) {
  const grug::DecodedInsn insn = grug::decode_insn(r.insn->raw);
  if (insn.kind == grug::InsnKind::ILLEGAL) {
    error = fmt::format("{:#010x} is not a GrUG instruction", r.insn->raw);
    return false;
  }
  if (r.first_slot + r.lane_count > m_rays.size() || r.lane_count > grug::TRAV_MAX_LANES) {
    error = fmt::format("warp of {} lanes at thread slot {} is outside the {} ray-register sets",
                        r.lane_count, r.first_slot, m_rays.size());
    return false;
  }
  if (insn.kind != grug::InsnKind::TRAV) {
    for (uint32_t m = r.active_mask; m; m &= m - 1) {
      const unsigned l = static_cast<unsigned>(__builtin_ctz(m));
      grug::execute_set_ray(insn, r.lanes[l].f, m_rays[r.first_slot + l]);
    }
    return true;
  }
  m_request.active_mask = r.active_mask;
  m_request.lane_count = r.lane_count;
  m_request.source = r.core;
  for (uint32_t l = 0; l < r.lane_count; ++l) {
    const bool on = (r.active_mask >> l) & 1;
    m_request.ray[l] = on ? m_rays[r.first_slot + l] : grug::RayRegisters{};
    float tmin = 0.0f;
    if (on)
      std::memcpy(&tmin, &r.lanes[l].f[insn.rs1], sizeof tmin);
    m_request.tmin[l] = tmin;
  }
  // The request's time: the issuing core's cycle (timed), else now.
  sc_core::sc_time offset = sc_core::SC_ZERO_TIME;
  if (m_timed) {
    const sc_core::sc_time at = m_kernel_start + m_cycle * static_cast<double>(r.cycle);
    if (at > sc_core::sc_time_stamp())
      offset = at - sc_core::sc_time_stamp();
  }
  sc_core::sc_time delay = offset;
  try {
    m_unit.trav(m_request, m_response, delay);
  } catch (const std::invalid_argument& e) {
    error = fmt::format("GrUG unit rejected the request: {}", e.what());
    return false;
  }
  delay = delay > offset ? delay - offset : sc_core::SC_ZERO_TIME;
  m_trav_time += delay;
  ++m_trav_requests;
  r.result_cycles = static_cast<uint64_t>(delay / m_cycle + 0.5);
  for (uint32_t m = r.active_mask; m; m &= m - 1) {
    const unsigned l = static_cast<unsigned>(__builtin_ctz(m));
    r.lanes[l].x[insn.rd == 0 ? cpu::X_SINK : insn.rd] = m_response.group[l];
  }
  return true;
}

} // namespace simt
