#include "models/simt/simt_core.h"

namespace simt {

SimtCore::SimtCore(uint32_t core, const SimtParams& params)
    : m_core(core), m_next(params.warps_per_core - 1) {
  for (uint32_t w = 0; w < params.warps_per_core; ++w)
    m_warps.push_back(std::make_unique<Warp>(
        core, w, params.warp_size, (core * params.warps_per_core + w) * params.warp_size));
}

bool SimtCore::idle() const {
  for (const auto& w : m_warps)
    if (!w->done())
      return false;
  return true;
}

} // namespace simt
