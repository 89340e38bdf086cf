/* SIMT benchmark kernels (bench/bench_simt): k_rays traverses one pseudo-random ray per thread
   through the split tree of firmware/simt/bench/bench_funcs.h and writes BT_RESULTS words. */
#include "bench_funcs.h"
#include "simt.h"

SIMT_KERNEL(k_rays);
void k_rays(void* arg) {
  const BtArgs* a = (const BtArgs*)arg;
  const uint32_t t = simt_thread_id();
  if (t >= a->n)
    return;
  bt_thread(a, (const BtNode*)a->nodes, (const BtTri*)a->tris, t,
            (uint32_t*)a->out + t * BT_RESULTS);
}
