#include "models/platform/simt_gdb_threads.h"

#include <fmt/format.h>

namespace platform {

std::vector<host::GdbStub::Threads::Thread> SimtGdbThreads::list() {
  std::vector<Thread> out;
  const simt::SimtParams& p = m_cluster.params();
  const bool ipdom = p.reconvergence == simt::Reconvergence::IPDOM;
  for (uint32_t c = 0; c < p.cores; ++c) {
    simt::SimtCore& core = m_cluster.core(c);
    for (uint32_t w = 0; w < core.num_warps(); ++w) {
      simt::Warp& warp = core.warp(w);
      uint32_t pc = 0, mask = 0;
      warp.next_lanes(ipdom, pc, mask);
      if (!mask)
        continue; // no live thread
      const unsigned lane = static_cast<unsigned>(__builtin_ctz(mask));
      out.push_back({2 + c * p.warps_per_core + w,
                     fmt::format("simt core {} warp {} lane {} (lanes {:#x} next, {:#x} live)", c,
                                 w, lane, mask, warp.live_mask()),
                     &warp.lanes()[lane], pc});
    }
  }
  return out;
}

} // namespace platform
