#pragma once
/// The SIMT cluster's warps as GDB threads of the host core's stub (read only): thread
/// 2 + core * warps_per_core + warp, shown by the lowest lane of those that run next, at
/// their pc. Listed while the host core is stopped, when the whole simulation stands still.

#include "models/host/gdb_stub.h"
#include "models/simt/simt_cluster.h"

#include <vector>

namespace platform {

class SimtGdbThreads : public host::GdbStub::Threads {
public:
  explicit SimtGdbThreads(simt::SimtCluster& cluster) : m_cluster(cluster) {}
  std::vector<Thread> list() override;

private:
  simt::SimtCluster& m_cluster;
};

} // namespace platform
