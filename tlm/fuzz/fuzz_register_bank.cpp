/// libFuzzer target for vp::RegisterBank over every block's generated register table: the
/// input is a bank choice and a sequence of bus accesses (any width, offset, command, byte
/// enables, streaming width, debug or not). Every access must answer with a response and at
/// most one log line, never crash; an OK b_transport is exactly one aligned word. Driven
/// directly through b_transport/transport_dbg: no simulation is elaborated or started.

#include "models/grug/generated/grug_regs.h"
#include "models/platform/generated/irq_controller_regs.h"
#include "models/platform/generated/sim_control_regs.h"
#include "models/platform/generated/uart_regs.h"
#include "models/simt/generated/simt_regs.h"
#include "tlm/log.h"
#include "tlm/register_bank.h"

#include <systemc>
#include <tlm>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

namespace {

constexpr const vp::RegisterBlockSpec* BLOCKS[] = {
    &grug::grug_regs::BLOCK,
    &platform::irq_controller_regs::BLOCK,
    &platform::sim_control_regs::BLOCK,
    &platform::uart_regs::BLOCK,
    &simt::simt_regs::BLOCK,
};
constexpr size_t NUM_BLOCKS = sizeof(BLOCKS) / sizeof(BLOCKS[0]);
constexpr unsigned WIDTHS[] = {1, 2, 4, 8};
constexpr unsigned MAX_DBG = 64; // longest debug access tried

/// Reads the input front to back; past the end every byte is 0.
class Input {
public:
  Input(const uint8_t* data, size_t size) : m_data(data), m_size(size) {}
  bool done() const { return m_pos >= m_size; }
  uint8_t byte() { return m_pos < m_size ? m_data[m_pos++] : 0; }
  uint64_t bytes(unsigned n) {
    uint64_t v = 0;
    for (unsigned i = 0; i < n; ++i)
      v |= uint64_t{byte()} << (8 * i);
    return v;
  }

private:
  const uint8_t* m_data;
  size_t m_size;
  size_t m_pos = 0;
};

/// One bank per block, built once (a module name can be used only once per process).
std::vector<std::unique_ptr<vp::RegisterBank>>& banks() {
  static std::vector<std::unique_ptr<vp::RegisterBank>> all = [] {
    vp::Log::get().set_console_level(vp::LogLevel::ERROR);
    std::vector<std::unique_ptr<vp::RegisterBank>> b;
    for (const vp::RegisterBlockSpec* spec : BLOCKS) {
      b.push_back(std::make_unique<vp::RegisterBank>(spec->name, *spec));
      // No SystemC process is running: synchronisation is a no-op.
      b.back()->set_sync([](sc_core::sc_time&) {});
    }
    return b;
  }();
  return all;
}

} // namespace

/// libsystemc needs an sc_main to link; libFuzzer owns main() and never calls it.
int sc_main(int, char*[]) {
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Input in(data, size);
  vp::RegisterBank& bank = *banks()[in.byte() % NUM_BLOCKS];
  bank.reset();
  const uint32_t block_size = bank.block().size;
  for (unsigned n = 0; !in.done() && n < 4096; ++n) {
    // op: bits 0-1 width, 2 write, 3 debug, 4 byte enables given, 5 short streaming width,
    //     6 no data pointer, 7 command IGNORE; offsets near the block unless the next byte
    //     says "far".
    const uint8_t op = in.byte();
    const uint8_t where = in.byte();
    uint64_t offset = 0;
    if (where & 0x80)
      offset = in.bytes(8); // anywhere in 64 bits
    else
      offset = ((uint64_t{where} << 8 | in.byte()) & 0x7fff) % (block_size + 64);
    unsigned len = WIDTHS[op & 3];
    const bool debug = op & 8;
    if (debug && (where & 0x40))
      len = 4 * (1 + in.byte() % (MAX_DBG / 4));
    std::array<unsigned char, MAX_DBG> buf{};
    const uint64_t value = in.bytes(8);
    std::memcpy(buf.data(), &value, sizeof(value));
    std::array<unsigned char, 8> be{};
    unsigned be_len = 0;
    if (op & 0x10) {
      const uint8_t pattern = in.byte();
      be_len = 1 + (pattern >> 5) % 8;
      for (unsigned i = 0; i < be_len; ++i)
        be[i] = (pattern >> i) & 1 ? TLM_BYTE_ENABLED : TLM_BYTE_DISABLED;
    }

    tlm::tlm_generic_payload gp;
    gp.set_command(op & 0x80   ? tlm::TLM_IGNORE_COMMAND
                   : op & 0x04 ? tlm::TLM_WRITE_COMMAND
                               : tlm::TLM_READ_COMMAND);
    gp.set_address(offset);
    gp.set_data_ptr(op & 0x40 ? nullptr : buf.data());
    gp.set_data_length(len);
    gp.set_streaming_width(op & 0x20 ? len / 2 : len);
    if (be_len) {
      gp.set_byte_enable_ptr(be.data());
      gp.set_byte_enable_length(be_len);
    }
    gp.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);

    const uint64_t warnings = vp::Log::get().count(vp::LogLevel::WARNING);
    if (debug) {
      const unsigned done = bank.transport_dbg(gp);
      if (done > len || done % 4 != 0)
        std::abort();
    } else {
      sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
      bank.b_transport(gp, delay);
      if (gp.get_response_status() == tlm::TLM_OK_RESPONSE && (len != 4 || offset % 4 != 0))
        std::abort(); // only aligned words may succeed
    }
    // Every access answers; a refused one logs exactly one warning, a good one none.
    const uint64_t logged = vp::Log::get().count(vp::LogLevel::WARNING) - warnings;
    if (gp.get_response_status() == tlm::TLM_INCOMPLETE_RESPONSE)
      std::abort();
    if (logged != (gp.get_response_status() == tlm::TLM_OK_RESPONSE ? 0u : 1u))
      std::abort();
  }
  return 0;
}
