/// SIMT cluster speed in functional mode: runs the k_all test kernel (firmware/simt: nested
/// if/else, loops, early returns, recursion, a jump-table switch, FP) on the default geometry
/// (30 cores x 4 warps x 16 lanes) under both reconvergence policies, and timed (as
/// platform.mode=timed), and prints simulated lane-instructions per host second; then the same C
/// natively. Usage: bench_simt [KERNEL_ELF [THREADS]]

#include "firmware/include/platform_map.h"
#include "firmware/simt/kernel_funcs.h"
#include "models/simt/simt_cluster.h"

#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

/// DRAM and the stack region as flat host memory with DMI.
class BenchMemory final : public simt::GlobalMemory {
public:
  BenchMemory(uint32_t dram, uint32_t stacks) : m_dram(dram), m_stack(stacks) {}
  uint8_t* dmi_page(uint32_t a) override { return locate(a, 1u << PAGE_BITS); }
  cpu::MemStatus access(uint32_t a, void* d, unsigned n, bool w,
                        simt::AccessError& error) override {
    uint8_t* p = locate(a, n);
    if (!p) {
      error.text = "unmapped address";
      return cpu::MemStatus::FAULT;
    }
    w ? std::memcpy(p, d, n) : std::memcpy(d, p, n);
    return cpu::MemStatus::OK;
  }
  uint8_t* locate(uint32_t a, uint32_t n) {
    if (a >= PLATFORM_DRAM_BASE && a - PLATFORM_DRAM_BASE + uint64_t{n} <= m_dram.size())
      return m_dram.data() + (a - PLATFORM_DRAM_BASE);
    if (a >= PLATFORM_SIMT_STACK_BASE &&
        a - PLATFORM_SIMT_STACK_BASE + uint64_t{n} <= m_stack.size())
      return m_stack.data() + (a - PLATFORM_SIMT_STACK_BASE);
    return nullptr;
  }
  void put(uint32_t a, uint32_t v) { std::memcpy(locate(a, 4), &v, 4); }

private:
  std::vector<uint8_t> m_dram;
  std::vector<uint8_t> m_stack;
};

constexpr uint32_t ARGS = 0x80100000u, IN = 0x80200000u, OUT = 0x80400000u;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

} // namespace

int main(int argc, char* argv[]) {
  const std::string path =
      argc > 1 ? argv[1] : GRUG_BINARY_DIR "/firmware/simt/simt_test_kernels.elf";
  const uint32_t threads =
      argc > 2 ? static_cast<uint32_t>(std::strtoul(argv[2], nullptr, 0)) : 30720;
  std::shared_ptr<const cpu::ElfImage> elf;
  try {
    elf = std::make_shared<cpu::ElfImage>(cpu::ElfImage::load_file(path));
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_simt: {}\n", e.what());
    return EXIT_FAILURE;
  }
  uint64_t native_check = 0;
  struct Mode {
    simt::Reconvergence policy;
    bool timed;
    const char* name;
  };
  for (const Mode mode : {Mode{simt::Reconvergence::IPDOM, false, "functional ipdom"},
                          Mode{simt::Reconvergence::MINSP_PC, false, "functional minsp_pc"},
                          Mode{simt::Reconvergence::IPDOM, true, "timed ipdom"}}) {
    simt::SimtParams p;
    p.reconvergence = mode.policy;
    p.timed = mode.timed;
    BenchMemory mem(16u << 20, p.thread_slots() * p.stack_bytes);
    elf->write_segments(
        [&](uint32_t a, const uint8_t* d, uint32_t n) { std::memcpy(mem.locate(a, n), d, n); });
    mem.put(ARGS, IN);
    mem.put(ARGS + 4, OUT);
    mem.put(ARGS + 8, threads);
    for (uint32_t t = 0; t < threads; ++t)
      mem.put(IN + 4 * t, (t * 2654435761u) % 5000u);
    simt::SimtCluster cluster(p, mem, nullptr);
    cluster.load_image(elf);
    const auto t0 = std::chrono::steady_clock::now();
    cluster.launch(*elf->symbol_address("k_all_entry"), ARGS, threads);
    cluster.run_to_completion();
    const double s = seconds_since(t0);
    const auto& k = cluster.kernel();
    if (cluster.state() != simt::SimtCluster::State::DONE) {
      fmt::print(stderr, "bench_simt: kernel did not complete\n");
      return EXIT_FAILURE;
    }
    fmt::print("simt {:19}: {} threads, {} warp insns, {} lane insns, efficiency {:.3f}, "
               "{} cycles, {:.3f} s, {:.1f} M lane-instructions/s\n",
               mode.name, threads, k.warp_instructions, k.lane_instructions,
               k.efficiency(p.warp_size), cluster.kernel_cycles(), s,
               double(k.lane_instructions) / s / 1e6);
  }
  const auto t0 = std::chrono::steady_clock::now();
  for (uint32_t t = 0; t < threads; ++t) {
    uint32_t r[KERNEL_RESULTS];
    kernel_compute(t, (t * 2654435761u) % 5000u, r);
    for (uint32_t v : r)
      native_check += v;
  }
  fmt::print("native: {:.4f} s for the same threads (checksum {})\n", seconds_since(t0),
             native_check);
  return EXIT_SUCCESS;
}
