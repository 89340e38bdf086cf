/// GrUG functional core and device speed, in host operations per CPU second:
///   hash     grug::hash_cell of random points in [-1, 1]^3 (512 grid)
///   cache    grug::HashCache lookups (64 KiB, 2-way, LRU) over a 256 KiB table, fill on miss
///   device   16-lane grug.trav requests through grug::GrugUnit (8 lanes, blocking cache)
///            backed by vp::Memory (100-cycle latency), 128 grid, a coherent warp stepping
///            along its rays (mostly hits), loosely timed
/// usage: bench_grug [OPERATIONS_PER_CASE]   (default 20000000; the device case runs 1/20)

#include "models/grug/grug_unit.h"
#include "models/grug_core/grug_hash.h"
#include "models/grug_core/hash_cache.h"

#include "tlm/memory.h"

#include <fmt/format.h>

#include <systemc>

#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <random>
#include <vector>

namespace {

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void report(const char* name, uint64_t ops, double seconds, uint64_t checksum) {
  fmt::print("{:<8} {:>12} ops  {:8.3f} s  {:10.2f} Mops/s  (checksum {:x})\n", name, ops, seconds,
             static_cast<double>(ops) / seconds * 1e-6, checksum);
}

void bench_hash(uint64_t n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::vector<uint32_t> bits(3 * 4096);
  for (uint32_t& b : bits)
    b = grug::float_bits(unit(rng));
  const grug::GridSize grid(9);
  uint64_t sum = 0;
  const double t0 = cpu_seconds();
  for (uint64_t i = 0; i < n; ++i) {
    const size_t k = 3 * (i & 4095);
    sum += grug::hash_cell(bits[k], bits[k + 1], bits[k + 2] ^ static_cast<uint32_t>(i & 1), grid)
               .cell;
  }
  report("hash", n, cpu_seconds() - t0, sum);
}

void bench_cache(uint64_t n) {
  grug::HashCache cache{grug::HashCacheConfig{}};
  std::mt19937_64 rng(2);
  std::vector<uint64_t> addresses(1 << 16);
  uint64_t hot = 0;
  for (uint64_t& a : addresses) {
    if (rng() % 32 == 0)
      hot = rng() % (256 * 1024);
    a = 0x9000'0000u + ((hot + rng() % 2048) % (256 * 1024) & ~uint64_t{1});
  }
  const std::vector<uint8_t> line(cache.line_bytes(), 0);
  const double t0 = cpu_seconds();
  for (uint64_t i = 0; i < n; ++i) {
    const grug::HashCacheLookup r = cache.lookup(addresses[i & 0xFFFF]);
    if (!r.hit)
      cache.fill(r.line_address, line.data());
  }
  report("cache", n, cpu_seconds() - t0, cache.hits());
}

struct Driver : sc_core::sc_module {
  sc_core::sc_port<grug::TravIf> port{"port"};
  tlm_utils::simple_initiator_socket<Driver> regs{"regs"};
  uint64_t requests = 0;
  uint64_t checksum = 0;
  double seconds = 0;

  SC_HAS_PROCESS(Driver);
  Driver(const sc_core::sc_module_name& name, uint64_t n) : sc_core::sc_module(name), requests(n) {
    SC_THREAD(run);
  }

  void write(uint32_t offset, uint32_t value) {
    tlm::tlm_generic_payload gp;
    gp.set_command(tlm::TLM_WRITE_COMMAND);
    gp.set_address(offset);
    gp.set_data_ptr(reinterpret_cast<unsigned char*>(&value));
    gp.set_data_length(4);
    gp.set_streaming_width(4);
    sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
    regs->b_transport(gp, delay);
    wait(delay);
  }

  void run() {
    write(0x010, 7u | 2u << 8); // CONFIG: 128 grid, 2-byte entries
    write(0x014, 0x0010'0000u); // HASH_TABLE_BASE
    write(0x018, 0x0800'0000u); // GROUP_TABLE_BASE
    write(0x008, 1u);           // CTRL.ENABLE
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    grug::TravRequest request;
    request.lane_count = 16;
    request.active_mask = 0xFFFF;
    for (uint32_t lane = 0; lane < 16; ++lane)
      for (int a = 0; a < 3; ++a) {
        request.ray[lane].origin[a] = unit(rng) * 0.01f;
        request.ray[lane].direction[a] = 0.5f + unit(rng) * 0.01f;
      }
    grug::TravResponse response;
    const double t0 = cpu_seconds();
    for (uint64_t i = 0; i < requests; ++i) {
      for (uint32_t lane = 0; lane < 16; ++lane)
        request.tmin[lane] = static_cast<float>(i % 64) * (1.0f / 128.0f);
      sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
      port->trav(request, response, delay);
      checksum += response.group[i & 15];
      wait(delay);
    }
    seconds = cpu_seconds() - t0;
  }
};

void bench_device(uint64_t n) {
  vp::Memory::Params mp;
  mp.size = uint64_t{1} << 28;
  vp::Memory memory("memory", mp);
  grug::GrugUnit unit("grug", grug::GrugUnitParams{});
  Driver driver("driver", n);
  driver.port.bind(unit.trav_in);
  driver.regs.bind(unit.in);
  unit.out.bind(memory.in);
  sc_core::sc_signal<bool> irq("irq");
  unit.irq.bind(irq);
  sc_core::sc_start();
  report("device", n, driver.seconds, driver.checksum);
  fmt::print("device   {} hits, {} misses, {} stall cycles, {} simulated cycles\n",
             unit.cache().hits(), unit.cache().misses(),
             unit.stats().to_json()["grug.stall_cycles"]["value"].get<uint64_t>(),
             static_cast<uint64_t>(sc_core::sc_time_stamp() / sc_core::sc_time(1, sc_core::SC_NS)));
}

} // namespace

int sc_main(int argc, char* argv[]) {
  const uint64_t n = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 20'000'000;
  bench_hash(n);
  bench_cache(n);
  bench_device(n / 20);
  return 0;
}
