/// The host core's traced interpreter loop and its trace lines (Params::trace_path).

#include "models/host/host_core_loop.h"

#include <cstdio>
#include <string>

namespace host {

template cpu::ExecResult HostCore::execute_loop<true>(uint64_t budget, uint64_t& executed);

void HostCore::trace_retired(uint64_t n, const cpu::Decoded& d, uint32_t pc, uint32_t addr,
                             uint32_t stored) {
  const std::string line = cpu::trace_line(n, d, pc, m_hart.x, m_hart.f, addr, stored);
  std::fputs(line.c_str(), m_trace.get());
  std::fputc('\n', m_trace.get());
}

} // namespace host
