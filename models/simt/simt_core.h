#pragma once
/// One SIMT core: `warps_per_core` resident warps sharing the core's issue slot, picked by a
/// round-robin warp scheduler (one warp instruction per pick). Functional: no timing here.

#include "models/simt/warp.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace simt {

class SimtCore {
public:
  SimtCore(uint32_t core, const SimtParams& params);

  /// The next warp with live threads after the last one picked (round robin), or nullptr.
  Warp* schedule() {
    const auto n = static_cast<uint32_t>(m_warps.size());
    for (uint32_t k = 0; k < n; ++k) {
      m_next = m_next + 1 == n ? 0 : m_next + 1;
      if (!m_warps[m_next]->done())
        return m_warps[m_next].get();
    }
    return nullptr;
  }
  Warp& warp(uint32_t index) { return *m_warps[index]; }
  uint32_t num_warps() const { return static_cast<uint32_t>(m_warps.size()); }
  uint32_t index() const { return m_core; }
  bool idle() const;

private:
  uint32_t m_core;
  uint32_t m_next;
  std::vector<std::unique_ptr<Warp>> m_warps;
};

} // namespace simt
