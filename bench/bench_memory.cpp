/// Memory transactions per host second: b_transport through vp::Router into vp::Memory,
/// loosely timed with a tlm_utils::tlm_quantumkeeper (global quantum 1 us, 1 GHz clock,
/// 8 modules x 8 bytes/cycle, 64-byte interleave, 100-cycle latency, bus 64 bytes/cycle), each
/// initiator over its own 1 MiB.
/// Prints one line per case: timed word and line accesses from one initiator, functional
/// b_transport, functional DMI, and 8 initiators contending in timed mode (temporally
/// decoupled, so their requests reach the memory out of time order). Times are process CPU
/// time.
/// usage: bench_memory [TRANSACTIONS_PER_CASE]   (default 4000000)

#include "tlm/memory.h"
#include "tlm/router.h"

#include <fmt/format.h>

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/tlm_quantumkeeper.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

namespace {

/// Process CPU time: the figures stay meaningful on a machine shared with other jobs.
struct Clock {
  using time_point = std::chrono::duration<double>;
  static time_point now() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return time_point(static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec));
  }
};

constexpr uint64_t DRAM_BASE = 0x8000'0000;
constexpr uint64_t FOOTPRINT = 1 << 20; // bytes each initiator walks over

enum class Mode { TIMED, FUNCTIONAL, DMI };

struct Case {
  const char* name;
  Mode mode;
  unsigned size; ///< bytes per transaction
  bool random;   ///< random addresses, else a sequential stream
};

/// Shared by the drivers of the contention case: when the last one finishes, the case ends.
struct Barrier {
  unsigned running = 0;
  Clock::time_point end;
  sc_core::sc_event go;
};

class Driver : public sc_core::sc_module {
public:
  tlm_utils::simple_initiator_socket<Driver> out{"out"};
  std::vector<Case> cases; // driver 0 only
  std::vector<double> seconds;
  uint64_t transactions = 0;
  uint64_t checksum = 0;
  std::vector<vp::Router*> routers;
  vp::Memory* memory = nullptr;
  Barrier* barrier = nullptr;
  bool leader = false;
  unsigned index = 0;
  uint64_t per_case = 0;
  Clock::time_point contention_start;

  SC_HAS_PROCESS(Driver);
  Driver(const sc_core::sc_module_name& name, unsigned seed)
      : sc_core::sc_module(name), m_rng(seed) {
    SC_THREAD(run);
  }

private:
  uint64_t next_random() {
    m_rng ^= m_rng << 13;
    m_rng ^= m_rng >> 7;
    m_rng ^= m_rng << 17;
    return m_rng;
  }

  void set_mode(Mode mode) {
    const bool timed = mode == Mode::TIMED;
    for (auto* r : routers)
      r->set_timed(timed);
    memory->set_timed(timed);
  }

  /// `count` transactions of case `c` over [base, base + FOOTPRINT).
  void transact(const Case& c, uint64_t count, uint64_t base) {
    tlm_utils::tlm_quantumkeeper qk;
    qk.reset();
    tlm::tlm_generic_payload gp;
    unsigned char data[64] = {};
    gp.set_data_ptr(data);
    gp.set_data_length(c.size);
    gp.set_streaming_width(c.size);
    // DMI regions are one page each: keep a small direct-mapped table of them.
    constexpr size_t DMI_SLOTS = 64;
    tlm::tlm_dmi dmi_table[DMI_SLOTS];
    bool have_dmi[DMI_SLOTS] = {};
    uint64_t sum = 0;
    uint64_t seq = 0;
    for (uint64_t i = 0; i < count; ++i) {
      const uint64_t offset = c.random ? (next_random() % FOOTPRINT) & ~uint64_t{c.size - 1}
                                       : (seq += c.size) % FOOTPRINT;
      const uint64_t addr = base + offset;
      const bool write = (i & 3) == 3;
      if (c.mode == Mode::DMI) {
        const size_t slot = (addr >> vp::Memory::PAGE_BITS) % DMI_SLOTS;
        tlm::tlm_dmi& dmi = dmi_table[slot];
        if (!have_dmi[slot] || addr < dmi.get_start_address() ||
            addr + c.size - 1 > dmi.get_end_address()) {
          gp.set_address(addr);
          have_dmi[slot] = out->get_direct_mem_ptr(gp, dmi);
          if (!have_dmi[slot]) {
            fmt::print(stderr, "bench_memory: DMI refused at 0x{:x}\n", addr);
            std::exit(1);
          }
        }
        unsigned char* p = dmi.get_dmi_ptr() + (addr - dmi.get_start_address());
        if (write)
          std::memcpy(p, data, c.size);
        else
          std::memcpy(data, p, c.size);
        qk.inc(sc_core::sc_time(1, sc_core::SC_NS));
      } else {
        gp.set_command(write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND);
        gp.set_address(addr);
        gp.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
        sc_core::sc_time delay = qk.get_local_time();
        out->b_transport(gp, delay);
        if (gp.is_response_error()) {
          fmt::print(stderr, "bench_memory: error response at 0x{:x}\n", addr);
          std::exit(1);
        }
        qk.set(delay + sc_core::sc_time(1, sc_core::SC_NS)); // blocking: wait for the data
      }
      sum += data[0];
      if (qk.need_sync())
        qk.sync();
    }
    qk.sync();
    checksum += sum;
    transactions += count;
  }

  void run() {
    if (leader) {
      for (const Case& c : cases) {
        set_mode(c.mode);
        const auto start = Clock::now();
        transact(c, per_case, DRAM_BASE);
        seconds.push_back((Clock::now() - start).count());
      }
      set_mode(Mode::TIMED);
      contention_start = Clock::now();
      barrier->go.notify(sc_core::SC_ZERO_TIME);
    }
    wait(barrier->go);
    const Case line{"", Mode::TIMED, 64, true};
    transact(line, per_case / 8, DRAM_BASE + index * FOOTPRINT);
    if (--barrier->running == 0)
      barrier->end = Clock::now();
  }

  uint64_t m_rng;
};

} // namespace

int sc_main(int argc, char* argv[]) {
  const uint64_t count = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 4000000;
  if (count < 8) {
    fmt::print(stderr, "bench_memory: TRANSACTIONS_PER_CASE must be at least 8\n");
    return 2;
  }
  tlm::tlm_global_quantum::instance().set(sc_core::sc_time(1, sc_core::SC_US));

  vp::Router::Params rp;
  rp.width_bytes = 64;
  rp.latency_cycles = 2;
  rp.crossbar = true;
  vp::Router bus("bus", rp);
  vp::Memory::Params mp;
  mp.size = uint64_t{1} << 31;
  mp.latency_cycles = 100;
  vp::Memory dram("dram", mp);
  bus.map("dram", DRAM_BASE, mp.size, dram.in);

  // Load every initiator's footprint first, as the platform's loader does with a program.
  std::vector<unsigned char> image(FOOTPRINT, 0x5A);
  for (unsigned i = 0; i < 8; ++i)
    dram.write(i * FOOTPRINT, image.data(), image.size());

  Barrier barrier;
  std::vector<std::unique_ptr<Driver>> drivers;
  for (unsigned i = 0; i < 8; ++i) {
    drivers.push_back(std::make_unique<Driver>(fmt::format("cpu{}", i).c_str(), 12345 + i));
    Driver& d = *drivers.back();
    d.out.bind(bus.initiator_socket(fmt::format("cpu{}", i)));
    d.routers = {&bus};
    d.memory = &dram;
    d.barrier = &barrier;
    d.per_case = count;
    d.index = i;
  }
  barrier.running = 8;
  Driver& lead = *drivers[0];
  lead.leader = true;
  lead.cases = {
      {"timed      4 B sequential (1 initiator)", Mode::TIMED, 4, false},
      {"timed      4 B random     (1 initiator)", Mode::TIMED, 4, true},
      {"timed     64 B random     (1 initiator)", Mode::TIMED, 64, true},
      {"functional 4 B random     (b_transport)", Mode::FUNCTIONAL, 4, true},
      {"functional 4 B random     (DMI)        ", Mode::DMI, 4, true},
  };
  sc_core::sc_start();

  fmt::print("bench_memory: {} transactions per case, router + memory, quantum 1 us\n", count);
  for (size_t i = 0; i < lead.cases.size(); ++i)
    fmt::print("  {}  {:8.2f} M transactions/s\n", lead.cases[i].name,
               static_cast<double>(count) / lead.seconds[i] * 1e-6);
  const double contended = (barrier.end - lead.contention_start).count();
  fmt::print("  timed     64 B random     (8 initiators) {:8.2f} M transactions/s\n",
             static_cast<double>(8 * (count / 8)) / contended * 1e-6);
  fmt::print("  pages {}  simulated {}  checksum {}\n", dram.pages_allocated(),
             sc_core::sc_time_stamp().to_string(), lead.checksum);
  return 0;
}
