/// Register accesses per host second through b_transport, loosely timed with a
/// tlm_utils::tlm_quantumkeeper (global quantum 1 us, 1 ns register latency). Prints one line
/// per case: plain reads, plain writes, writes with a bound handler, reads with a bound handler,
/// and reads of a register that synchronises on every access.
/// usage: bench_registers [ACCESSES_PER_CASE]   (default 20000000)

#include "models/grug/generated/grug_regs.h"
#include "tlm/register_bank.h"

#include <fmt/format.h>

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/tlm_quantumkeeper.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

namespace gr = grug::grug_regs;

struct Case {
  const char* name;
  tlm::tlm_command command;
  uint32_t offset;
  uint64_t accesses;
};

class Driver : public sc_core::sc_module {
public:
  tlm_utils::simple_initiator_socket<Driver> out{"out"};
  std::vector<Case> cases;
  std::vector<double> seconds;
  uint64_t checksum = 0;

  SC_HAS_PROCESS(Driver);
  explicit Driver(const sc_core::sc_module_name& name) : sc_core::sc_module(name) {
    SC_THREAD(run);
  }

private:
  void run() {
    tlm_utils::tlm_quantumkeeper qk;
    qk.reset();
    tlm::tlm_generic_payload gp;
    uint32_t data = 0;
    gp.set_data_ptr(reinterpret_cast<unsigned char*>(&data));
    gp.set_data_length(4);
    gp.set_streaming_width(4);
    for (const Case& c : cases) {
      gp.set_command(c.command);
      gp.set_address(c.offset);
      uint64_t sum = 0;
      const auto start = std::chrono::steady_clock::now();
      for (uint64_t n = 0; n < c.accesses; ++n) {
        data = static_cast<uint32_t>(n);
        gp.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
        sc_core::sc_time delay = qk.get_local_time();
        out->b_transport(gp, delay);
        qk.set(delay);
        if (qk.need_sync())
          qk.sync();
        sum += data;
      }
      qk.sync();
      const auto stop = std::chrono::steady_clock::now();
      if (gp.get_response_status() != tlm::TLM_OK_RESPONSE)
        fmt::print(stderr, "bench_registers: {} answered {}\n", c.name, gp.get_response_string());
      seconds.push_back(std::chrono::duration<double>(stop - start).count());
      checksum += sum;
    }
  }
};

/// A GrUG-like model: its bank built from the generated table, handlers bound to members.
class Device : public sc_core::sc_module {
public:
  uint64_t m_writes = 0;
  uint32_t m_live = 0;
  void write_ctrl(uint32_t, uint32_t new_value) { m_writes += new_value & 1; }
  uint32_t read_count() { return ++m_live; }

  vp::RegisterBank regs;

  explicit Device(const sc_core::sc_module_name& name)
      : sc_core::sc_module(name), regs("regs", gr::BLOCK, sc_core::sc_time(1, sc_core::SC_NS)) {
    regs.reg(gr::CTRL_INDEX).on_write(this, &Device::write_ctrl);
    regs.reg(gr::PERF_RAYS_INDEX).on_read(this, &Device::read_count);
    regs.reg(gr::STATUS_INDEX).sync_on_read();
  }
};

} // namespace

int sc_main(int argc, char* argv[]) {
  const uint64_t n = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 20000000ull;
  if (n == 0) {
    fmt::print(stderr, "bench_registers: ACCESSES_PER_CASE '{}' must be a positive integer\n",
               argc > 1 ? argv[1] : "");
    return 2;
  }
  tlm_utils::tlm_quantumkeeper::set_global_quantum(sc_core::sc_time(1, sc_core::SC_US));
  Device dev("dev");
  Driver drv("drv");
  drv.out.bind(dev.regs.in);
  drv.cases = {
      {"read  RW register (HASH_TABLE_BASE)", tlm::TLM_READ_COMMAND, gr::HASH_TABLE_BASE_OFFSET, n},
      {"write RW register (HASH_TABLE_BASE)", tlm::TLM_WRITE_COMMAND, gr::HASH_TABLE_BASE_OFFSET,
       n},
      {"write with on_write handler (CTRL)", tlm::TLM_WRITE_COMMAND, gr::CTRL_OFFSET, n},
      {"read  with on_read handler (PERF_RAYS)", tlm::TLM_READ_COMMAND, gr::PERF_RAYS_OFFSET, n},
      {"read  with sync_on_read (STATUS)", tlm::TLM_READ_COMMAND, gr::STATUS_OFFSET, n / 10},
  };
  sc_core::sc_start();
  fmt::print("bench_registers: b_transport, LT with tlm_quantumkeeper (quantum 1 us), "
             "{} accesses per case\n",
             n);
  for (size_t i = 0; i < drv.cases.size(); ++i) {
    const double rate = static_cast<double>(drv.cases[i].accesses) / drv.seconds[i];
    fmt::print("  {:<42} {:8.2f} M accesses/s\n", drv.cases[i].name, rate / 1e6);
  }
  fmt::print("  simulated time {}, checksum {}\n", sc_core::sc_time_stamp().to_string(),
             drv.checksum + dev.m_writes);
  return 0;
}
