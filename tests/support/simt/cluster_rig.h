#pragma once
/// A SIMT cluster on SimtTestMemory (no SystemC, no bus) with a kernel image written to the
/// memory and loaded on the cluster (its reconvergence table and symbols).

#include "models/cpu/elf_image.h"
#include "models/simt/simt_cluster.h"
#include "models/simt/simt_params.h"
#include "tests/support/simt/simt_test_memory.h"

#include <cstdint>
#include <memory>
#include <utility>

namespace simt::test {

struct ClusterRig {
  SimtParams params;
  SimtTestMemory mem; ///< `dram_bytes` of DRAM and every thread slot's stack
  std::shared_ptr<const cpu::ElfImage> elf;
  SimtCluster cluster;

  ClusterRig(const SimtParams& p, std::shared_ptr<const cpu::ElfImage> image, uint32_t dram_bytes,
             bool counts_traffic = true)
      : params(p), mem(dram_bytes, p.thread_slots() * p.stack_bytes, counts_traffic),
        elf(std::move(image)), cluster(p, mem, nullptr) {
    mem.load(*elf);
    cluster.load_image(elf);
  }
};

} // namespace simt::test
