#pragma once
/// The SIMT tests' small cluster geometry.

#include "models/simt/simt_params.h"

namespace simt::test {

/// 2 cores x 2 warps of 16 lanes (8 execution lanes), 4 KiB stacks, functional.
inline SimtParams small_params(Reconvergence policy) {
  SimtParams p;
  p.cores = 2;
  p.warps_per_core = 2;
  p.warp_size = 16;
  p.lanes = 8;
  p.stack_bytes = 4096;
  p.reconvergence = policy;
  return p;
}

} // namespace simt::test
