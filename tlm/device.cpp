#include "tlm/device.h"

namespace vp {

Device::Device(const sc_core::sc_module_name& name, const RegisterBlockSpec& block,
               const sc_core::sc_time& cycle, uint32_t register_latency, StatGroup* stats_parent)
    : sc_core::sc_module(name), regs("regs", block, cycle * static_cast<double>(register_latency)),
      in(regs.in) {
  if (stats_parent != nullptr) {
    m_stats = &stats_parent->child(basename());
  } else {
    m_own_stats = std::make_unique<StatGroup>(basename());
    m_stats = m_own_stats.get();
  }
}

uint32_t Device::register_latency_key(Config& config, const std::string& key,
                                      uint32_t default_cycles, const std::string& block) {
  return config.get_in_range<uint32_t>(key, default_cycles, 0, 1000,
                                       "cycles per " + block + " register access");
}

} // namespace vp
