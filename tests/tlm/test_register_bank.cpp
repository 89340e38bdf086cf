/// vp::RegisterBank through a real TLM socket: access policies, field masks, error responses
/// with their single log line, bound behaviour, arrays, time synchronisation, debug access.

#include "tests/tlm/register_test_harness.h"
#include "tlm/log.h"
#include "tlm/register_bank.h"

#include <gtest/gtest.h>

#include <systemc>

#include <cstring>
#include <iterator>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace {

using sc_core::SC_NS;
using sc_core::sc_time;
using tlm::TLM_ADDRESS_ERROR_RESPONSE;
using tlm::TLM_BURST_ERROR_RESPONSE;
using tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE;
using tlm::TLM_COMMAND_ERROR_RESPONSE;
using tlm::TLM_OK_RESPONSE;
using tlm::TLM_READ_COMMAND;
using tlm::TLM_WRITE_COMMAND;
using vp::Access;
using vp_test::RegisterInitiator;

// A block exercising every policy. Offsets are the test's own, not a model's.
constexpr uint32_t ID = 0x00, CTRL = 0x04, STATUS = 0x08, KEY = 0x0c, COUNTER = 0x10, FLAGS = 0x14,
                   EVENT = 0x18, DATA = 0x20, LUT = 0x40, LUT_STRIDE = 8;
constexpr uint32_t CTRL_ENABLE = 1u << 0, CTRL_START = 1u << 1, CTRL_MODE = 3u << 4,
                   CTRL_READY = 1u << 8;
constexpr uint32_t STATUS_ERR_A = 1u << 0, STATUS_ERR_B = 1u << 1, STATUS_STATE = 0xfu << 4;

constexpr vp::FieldSpec CTRL_FIELDS[] = {
    {"ENABLE", 0, 1, Access::RW, false, 0},
    {"START", 1, 1, Access::WO, true, 0},
    {"MODE", 4, 2, Access::RW, false, 2},
    {"READY", 8, 1, Access::RO, false, 1},
};
constexpr vp::FieldSpec STATUS_FIELDS[] = {
    {"ERR_A", 0, 1, Access::W1C, false, 0},
    {"ERR_B", 1, 1, Access::W1C, false, 0},
    {"STATE", 4, 4, Access::RO, false, 3},
};
constexpr vp::FieldSpec FLAGS_FIELDS[] = {{"SET", 0, 8, Access::W1S, false, 0}};
constexpr vp::FieldSpec EVENT_FIELDS[] = {{"COUNT", 0, 16, Access::RCLR, false, 0}};

constexpr vp::RegisterSpec TEST_REGISTERS[] = {
    {"ID", ID, 0xcafef00d, Access::RO, 1, 4, nullptr, 0, "identification"},
    {"CTRL", CTRL, 0x120, Access::RW, 1, 4, CTRL_FIELDS, std::size(CTRL_FIELDS), "control"},
    {"STATUS", STATUS, 0x30, Access::RW, 1, 4, STATUS_FIELDS, std::size(STATUS_FIELDS), "status"},
    {"KEY", KEY, 0, Access::WO, 1, 4, nullptr, 0, "write-only key"},
    {"COUNTER", COUNTER, 0, Access::WCLR, 1, 4, nullptr, 0, "any write clears"},
    {"FLAGS", FLAGS, 0, Access::RW, 1, 4, FLAGS_FIELDS, std::size(FLAGS_FIELDS), "write 1 sets"},
    {"EVENT", EVENT, 0, Access::RW, 1, 4, EVENT_FIELDS, std::size(EVENT_FIELDS), "read clears"},
    {"DATA", DATA, 0x12345678, Access::RW, 1, 4, nullptr, 0, "plain read-write"},
    {"LUT", LUT, 0, Access::RW, 4, LUT_STRIDE, nullptr, 0, "array of four"},
};
constexpr vp::RegisterBlockSpec TEST_BLOCK = {"test_regs", 0x100, TEST_REGISTERS,
                                              std::size(TEST_REGISTERS)};

const sc_time LATENCY(10, SC_NS);

/// A model owning a bank, with behaviour bound to member functions in its constructor.
class Device : public sc_core::sc_module {
public:
  std::vector<std::pair<uint32_t, uint32_t>> m_ctrl_writes; ///< (old, new) per bus write
  uint32_t m_live_state = 3;                                ///< what STATUS.STATE reads
  int m_status_reads = 0;
  std::vector<std::pair<uint32_t, uint32_t>> m_lut_writes; ///< (index, new)
  int m_starts = 0;

  void write_ctrl(uint32_t old_value, uint32_t new_value) {
    m_ctrl_writes.emplace_back(old_value, new_value);
    if (new_value & CTRL_START)
      ++m_starts;
  }
  uint32_t read_status() {
    ++m_status_reads;
    vp::Register& r = regs.reg("STATUS");
    return (r.get() & ~STATUS_STATE) | (m_live_state << 4);
  }
  void write_lut(uint32_t index, uint32_t, uint32_t new_value) {
    m_lut_writes.emplace_back(index, new_value);
  }

  vp::RegisterBank regs;

  explicit Device(const sc_core::sc_module_name& name)
      : sc_core::sc_module(name), regs("regs", TEST_BLOCK, LATENCY) {
    regs.reg("CTRL").on_write(this, &Device::write_ctrl);
    regs.reg("STATUS").on_read(this, &Device::read_status);
    regs.array("LUT").on_write(this, &Device::write_lut);
  }
};

/// Device + initiator on a bound socket; run() elaborates and simulates the script.
struct Top {
  Device dev{"dev"};
  RegisterInitiator init{"init"};
  Top() { init.out.bind(dev.regs.in); }
  void run(std::function<void(RegisterInitiator&)> script) {
    init.script = std::move(script);
    sc_core::sc_start();
  }
};

uint64_t warnings() {
  return vp::Log::get().count(vp::LogLevel::WARNING);
}

TEST(RegisterBank, ResetValuesReadBackAndResetRestoresThem) {
  Top top;
  top.run([&](RegisterInitiator& i) {
    EXPECT_EQ(read_ok(i, ID), 0xcafef00du);
    EXPECT_EQ(read_ok(i, CTRL), 0x120u); // MODE=2, READY=1
    EXPECT_EQ(read_ok(i, STATUS), 0x30u);
    EXPECT_EQ(read_ok(i, DATA), 0x12345678u);
    for (uint32_t k = 0; k < 4; ++k)
      EXPECT_EQ(read_ok(i, LUT + k * LUT_STRIDE), 0u);
    write_ok(i, DATA, 1);
    write_ok(i, CTRL, CTRL_ENABLE);
    top.dev.regs.reset();
    EXPECT_EQ(read_ok(i, DATA), 0x12345678u);
    EXPECT_EQ(read_ok(i, CTRL), 0x120u);
  });
  EXPECT_EQ(top.dev.regs.reg("CTRL").reset_value(), 0x120u);
  EXPECT_EQ(top.dev.regs.num_registers(), 12u); // 8 plain + 4 array elements
}

TEST(RegisterBank, ReadWriteRegisterStoresEveryBit) {
  Top top;
  top.run([&](RegisterInitiator& i) {
    for (uint32_t v : {0u, 0xffffffffu, 0xa5a55a5au}) {
      write_ok(i, DATA, v);
      EXPECT_EQ(read_ok(i, DATA), v);
    }
  });
  EXPECT_EQ(top.dev.regs.reg("DATA").get(), 0xa5a55a5au);
}

TEST(RegisterBank, FieldMasksApplyPerFieldPolicy) {
  Top top;
  top.run([&](RegisterInitiator& i) {
    const uint64_t before = warnings();
    write_ok(i, CTRL, 0xffffffffu); // RW bits take it, RO and reserved bits ignore it
    EXPECT_EQ(warnings(), before) << "a write touching RO fields of a writable register is legal";
    // ENABLE=1, MODE=3, READY stays 1, START is write-only and single-pulse, reserved = 0.
    EXPECT_EQ(read_ok(i, CTRL), CTRL_ENABLE | CTRL_MODE | CTRL_READY);
    write_ok(i, CTRL, 0);
    EXPECT_EQ(read_ok(i, CTRL), CTRL_READY);
  });
  const vp::Register& ctrl = top.dev.regs.reg("CTRL");
  EXPECT_EQ(ctrl.readable_mask(), CTRL_ENABLE | CTRL_MODE | CTRL_READY);
  EXPECT_EQ(ctrl.writable_mask(), CTRL_ENABLE | CTRL_START | CTRL_MODE);
  EXPECT_EQ(ctrl.defined_mask(), CTRL_ENABLE | CTRL_START | CTRL_MODE | CTRL_READY);
}

TEST(RegisterBank, WriteToReadOnlyRegisterIsCommandErrorWithOneLogLine) {
  Top top;
  top.run([&](RegisterInitiator& i) {
    const uint64_t before = warnings();
    EXPECT_EQ(i.write(ID, 0), TLM_COMMAND_ERROR_RESPONSE);
    EXPECT_EQ(warnings(), before + 1);
    EXPECT_EQ(i.last_delay, LATENCY) << "the bank answers errors in its access time too";
    EXPECT_EQ(read_ok(i, ID), 0xcafef00du);
  });
}

TEST(RegisterBank, WriteOnlyReadsAsZeroAndKeepsItsValue) {
  Top top;
  top.run([&](RegisterInitiator& i) {
    write_ok(i, KEY, 0xabcd1234u);
    EXPECT_EQ(read_ok(i, KEY), 0u);
  });
  EXPECT_EQ(top.dev.regs.reg("KEY").get(), 0xabcd1234u);
}

TEST(RegisterBank, WriteOneToClearClearsOnlyWrittenOnes) {
  Top top;
  top.dev.m_live_state = 3;
  top.run([&](RegisterInitiator& i) {
    top.dev.regs.reg("STATUS").set_bits(STATUS_ERR_A | STATUS_ERR_B); // hardware raises both
    EXPECT_EQ(read_ok(i, STATUS), 0x33u);
    write_ok(i, STATUS, 0); // zeros leave flags alone
    EXPECT_EQ(read_ok(i, STATUS), 0x33u);
    write_ok(i, STATUS, STATUS_ERR_A | STATUS_STATE); // RO STATE ignores the write
    EXPECT_EQ(read_ok(i, STATUS), 0x32u);
    write_ok(i, STATUS, STATUS_ERR_B);
    EXPECT_EQ(read_ok(i, STATUS), 0x30u);
  });
}

TEST(RegisterBank, WriteOneToSetAnyWriteClearsAndReadClears) {
  Top top;
  top.run([&](RegisterInitiator& i) {
    write_ok(i, FLAGS, 0x05);
    write_ok(i, FLAGS, 0x100 | 0x30); // bit 8 is reserved
    EXPECT_EQ(read_ok(i, FLAGS), 0x35u);
    write_ok(i, FLAGS, 0);
    EXPECT_EQ(read_ok(i, FLAGS), 0x35u) << "writing 0 to W1S bits changes nothing";

    top.dev.regs.reg("COUNTER").set(41);
    EXPECT_EQ(read_ok(i, COUNTER), 41u);
    write_ok(i, COUNTER, 0x777); // any value clears
    EXPECT_EQ(read_ok(i, COUNTER), 0u);

    top.dev.regs.reg("EVENT").set(9);
    EXPECT_EQ(read_ok(i, EVENT), 9u);
    EXPECT_EQ(read_ok(i, EVENT), 0u) << "a bus read clears an RCLR field";
    const uint64_t before = warnings();
    EXPECT_EQ(i.write(EVENT, 1), TLM_COMMAND_ERROR_RESPONSE) << "RCLR is read-only";
    EXPECT_EQ(warnings(), before + 1);
  });
}

TEST(RegisterBank, UnmappedOffsetsAreAddressErrorsWithOneLogLineEach) {
  Top top;
  top.run([&](RegisterInitiator& i) {
    for (uint64_t addr : {0x1cull, 0x44ull, 0xfcull, 0x100ull, 0x1000ull, 0xffffffff0ull}) {
      const uint64_t before = warnings();
      uint32_t v = 0;
      EXPECT_EQ(i.read(addr, v), TLM_ADDRESS_ERROR_RESPONSE) << std::hex << addr;
      EXPECT_EQ(warnings(), before + 1) << std::hex << addr;
      EXPECT_EQ(i.write(addr, 1), TLM_ADDRESS_ERROR_RESPONSE) << std::hex << addr;
      EXPECT_EQ(warnings(), before + 2) << std::hex << addr;
    }
  });
}

TEST(RegisterBank, WrongSizeAndMisalignmentAreBurstErrorsWithOneLogLineEach) {
  Top top;
  top.run([&](RegisterInitiator& i) {
    unsigned char buf[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    const auto expect_burst = [&](tlm::tlm_command cmd, uint64_t addr, unsigned len,
                                  unsigned width) {
      const uint64_t before = warnings();
      EXPECT_EQ(i.access(cmd, addr, buf, len, {}, width), TLM_BURST_ERROR_RESPONSE)
          << "addr 0x" << std::hex << addr << " len " << std::dec << len;
      EXPECT_EQ(warnings(), before + 1);
    };
    expect_burst(TLM_READ_COMMAND, DATA, 1, 0);
    expect_burst(TLM_WRITE_COMMAND, DATA, 2, 0);
    expect_burst(TLM_READ_COMMAND, DATA, 8, 0);
    expect_burst(TLM_WRITE_COMMAND, DATA + 2, 4, 0); // misaligned
    expect_burst(TLM_READ_COMMAND, DATA + 1, 4, 0);
    expect_burst(TLM_WRITE_COMMAND, DATA, 4, 2); // streaming width below the word
  });
  EXPECT_EQ(top.dev.regs.reg("DATA").get(), 0x12345678u) << "no failed write took effect";
}

TEST(RegisterBank, PartialByteEnablesAreRejectedAndFullOnesAccepted) {
  Top top;
  top.run([&](RegisterInitiator& i) {
    uint32_t v = 0x11223344;
    unsigned char buf[4];
    std::memcpy(buf, &v, 4);
    const uint64_t before = warnings();
    EXPECT_EQ(i.access(TLM_WRITE_COMMAND, DATA, buf, 4, {0xff, 0x00, 0xff, 0x00}),
              TLM_BYTE_ENABLE_ERROR_RESPONSE);
    EXPECT_EQ(warnings(), before + 1);
    EXPECT_EQ(read_ok(i, DATA), 0x12345678u);
    EXPECT_EQ(i.access(TLM_WRITE_COMMAND, DATA, buf, 4, {0xff, 0xff, 0xff, 0xff}), TLM_OK_RESPONSE);
    EXPECT_EQ(i.access(TLM_READ_COMMAND, DATA, buf, 4, {0xff}), TLM_OK_RESPONSE)
        << "a shorter byte-enable pattern repeats over the data";
    std::memcpy(&v, buf, 4);
    EXPECT_EQ(v, 0x11223344u);
    EXPECT_EQ(warnings(), before + 1);
  });
}

TEST(RegisterBank, WriteHandlerSeesOldAndNewValueAndSinglePulse) {
  Top top;
  top.run([&](RegisterInitiator& i) {
    write_ok(i, CTRL, CTRL_ENABLE | CTRL_START);
    EXPECT_EQ(read_ok(i, CTRL) & CTRL_START, 0u);
    write_ok(i, CTRL, CTRL_ENABLE); // no new start
  });
  ASSERT_EQ(top.dev.m_ctrl_writes.size(), 2u);
  EXPECT_EQ(top.dev.m_ctrl_writes[0].first, 0x120u);
  EXPECT_EQ(top.dev.m_ctrl_writes[0].second, CTRL_READY | CTRL_START | CTRL_ENABLE);
  EXPECT_EQ(top.dev.m_ctrl_writes[1].first, CTRL_READY | CTRL_ENABLE) << "pulse cleared";
  EXPECT_EQ(top.dev.m_ctrl_writes[1].second, CTRL_READY | CTRL_ENABLE);
  EXPECT_EQ(top.dev.m_starts, 1);
}

TEST(RegisterBank, ReadHandlerSuppliesTheLiveValue) {
  Top top;
  top.run([&](RegisterInitiator& i) {
    top.dev.m_live_state = 7;
    EXPECT_EQ(read_ok(i, STATUS), 0x70u);
    top.dev.m_live_state = 2;
    EXPECT_EQ(read_ok(i, STATUS), 0x20u);
  });
  EXPECT_EQ(top.dev.m_status_reads, 2);
}

TEST(RegisterBank, ArraysDecodeAtTheirStrideAndPassTheIndex) {
  Top top;
  top.run([&](RegisterInitiator& i) {
    for (uint32_t k = 0; k < 4; ++k)
      write_ok(i, LUT + k * LUT_STRIDE, 100 + k);
    for (uint32_t k = 0; k < 4; ++k)
      EXPECT_EQ(read_ok(i, LUT + k * LUT_STRIDE), 100 + k);
    uint32_t v = 0;
    EXPECT_EQ(i.read(LUT + 4, v), TLM_ADDRESS_ERROR_RESPONSE) << "gap between elements";
    EXPECT_EQ(i.read(LUT + 4 * LUT_STRIDE, v), TLM_ADDRESS_ERROR_RESPONSE) << "past the end";
  });
  ASSERT_EQ(top.dev.m_lut_writes.size(), 4u);
  for (uint32_t k = 0; k < 4; ++k) {
    EXPECT_EQ(top.dev.m_lut_writes[k].first, k);
    EXPECT_EQ(top.dev.m_lut_writes[k].second, 100 + k);
  }
  vp::RegisterArray& lut = top.dev.regs.array("LUT");
  EXPECT_EQ(lut.size(), 4u);
  EXPECT_EQ(lut[3].name(), "LUT[3]");
  EXPECT_EQ(lut[3].offset(), LUT + 3 * LUT_STRIDE);
  EXPECT_EQ(top.dev.regs.find(LUT + 2 * LUT_STRIDE), &lut[2]);
  EXPECT_THROW(lut[4], std::out_of_range);
  EXPECT_THROW(top.dev.regs.reg("NOPE"), std::out_of_range);
}

TEST(RegisterBank, EveryAccessAddsTheBankLatency) {
  Top top;
  top.init.issue_delay = sc_time(3, SC_NS);
  top.run([&](RegisterInitiator& i) {
    read_ok(i, DATA);
    EXPECT_EQ(i.last_delay, sc_time(13, SC_NS));
    write_ok(i, DATA, 5);
    EXPECT_EQ(i.last_delay, sc_time(13, SC_NS));
    top.dev.regs.set_access_latency(sc_time(1, SC_NS));
    read_ok(i, DATA);
    EXPECT_EQ(i.last_delay, sc_time(4, SC_NS));
    EXPECT_EQ(sc_core::sc_time_stamp(), sc_time(30, SC_NS));
  });
}

TEST(RegisterBank, SyncHookGetsTheAccessDelayBeforeTheHandlerRuns) {
  Top top;
  std::vector<sc_time> synced;
  std::vector<sc_time> handler_times;
  top.dev.regs.set_sync([&](sc_time& delay) {
    synced.push_back(delay);
    sc_core::wait(delay);
    delay = sc_core::SC_ZERO_TIME;
  });
  top.dev.regs.reg("STATUS").sync_on_read();
  top.dev.regs.reg("CTRL").sync_on_write();
  top.dev.regs.reg("DATA").on_write(
      [&](uint32_t, uint32_t) { handler_times.push_back(sc_core::sc_time_stamp()); });
  top.dev.regs.reg("CTRL").on_write(
      [&](uint32_t, uint32_t) { handler_times.push_back(sc_core::sc_time_stamp()); });
  top.init.issue_delay = sc_time(5, SC_NS);
  top.run([&](RegisterInitiator& i) {
    read_ok(i, STATUS); // synced: t=0 + 5 + 10
    EXPECT_EQ(i.last_delay, sc_core::SC_ZERO_TIME) << "the sync consumed the delay";
    EXPECT_EQ(sc_core::sc_time_stamp(), sc_time(15, SC_NS));
    write_ok(i, DATA, 1); // not synced: handler at t=15, returns 15 ns to the initiator
    EXPECT_EQ(i.last_delay, sc_time(15, SC_NS));
    write_ok(i, CTRL, CTRL_ENABLE); // synced write: handler at t=30 + 15
    write_ok(i, STATUS, 0);         // sync_on_read only: no sync on a write
    read_ok(i, CTRL);               // sync_on_write only: no sync on a read
  });
  ASSERT_EQ(synced.size(), 2u);
  EXPECT_EQ(synced[0], sc_time(15, SC_NS));
  EXPECT_EQ(synced[1], sc_time(15, SC_NS));
  ASSERT_EQ(handler_times.size(), 2u);
  EXPECT_EQ(handler_times[0], sc_time(15, SC_NS));
  EXPECT_EQ(handler_times[1], sc_time(45, SC_NS));
}

TEST(RegisterBank, DefaultSyncWaitsInTheCallingThread) {
  Top top;
  sc_time seen;
  top.dev.regs.reg("DATA").sync_on_write().on_write(
      [&](uint32_t, uint32_t) { seen = sc_core::sc_time_stamp(); });
  top.init.issue_delay = sc_time(2, SC_NS);
  top.run([&](RegisterInitiator& i) {
    write_ok(i, DATA, 3);
    EXPECT_EQ(i.last_delay, sc_core::SC_ZERO_TIME);
  });
  EXPECT_EQ(seen, sc_time(12, SC_NS));
}

TEST(RegisterBank, DebugAccessBypassesHandlersAndPolicy) {
  Top top;
  top.run([&](RegisterInitiator& i) {
    top.dev.regs.reg("EVENT").set(6);
    write_ok(i, KEY, 0x5555);
    unsigned char buf[16] = {};
    tlm::tlm_response_status status = tlm::TLM_INCOMPLETE_RESPONSE;
    // Words KEY, COUNTER, FLAGS, EVENT in one debug read: WO reads back, RCLR is not cleared.
    EXPECT_EQ(i.debug(TLM_READ_COMMAND, KEY, buf, 16, &status), 16u);
    EXPECT_EQ(status, TLM_OK_RESPONSE);
    uint32_t words[4];
    std::memcpy(words, buf, 16);
    EXPECT_EQ(words[0], 0x5555u);
    EXPECT_EQ(words[3], 6u);
    EXPECT_EQ(read_ok(i, EVENT), 6u);
    // A debug write sets a read-only register and calls no handler.
    uint32_t v = 0x0badcafe;
    std::memcpy(buf, &v, 4);
    EXPECT_EQ(i.debug(TLM_WRITE_COMMAND, ID, buf, 4), 4u);
    EXPECT_EQ(read_ok(i, ID), 0x0badcafeu);
    v = CTRL_START | CTRL_ENABLE;
    std::memcpy(buf, &v, 4);
    EXPECT_EQ(i.debug(TLM_WRITE_COMMAND, CTRL, buf, 4), 4u);
    EXPECT_EQ(i.debug(TLM_READ_COMMAND, STATUS, buf, 4), 4u);
    // A debug read stops at the first unmapped word; one that starts there is an error.
    EXPECT_EQ(i.debug(TLM_READ_COMMAND, EVENT, buf, 8), 4u);
    const uint64_t before = warnings();
    EXPECT_EQ(i.debug(TLM_READ_COMMAND, 0x1c, buf, 4, &status), 0u);
    EXPECT_EQ(status, TLM_ADDRESS_ERROR_RESPONSE);
    EXPECT_EQ(i.debug(TLM_READ_COMMAND, DATA + 1, buf, 4, &status), 0u);
    EXPECT_EQ(status, TLM_BURST_ERROR_RESPONSE);
    EXPECT_EQ(warnings(), before + 2);
    EXPECT_EQ(sc_core::sc_time_stamp(), 3 * LATENCY) << "debug accesses take no time";
  });
  EXPECT_TRUE(top.dev.m_ctrl_writes.empty());
  EXPECT_EQ(top.dev.m_starts, 0);
  EXPECT_EQ(top.dev.m_status_reads, 0);
  EXPECT_EQ(top.dev.regs.reg("CTRL").get(), CTRL_START | CTRL_ENABLE);
}

TEST(RegisterBank, IgnoreCommandIsAcceptedWithoutEffect) {
  Top top;
  top.run([&](RegisterInitiator& i) {
    unsigned char buf[4] = {0xff, 0xff, 0xff, 0xff};
    EXPECT_EQ(i.access(tlm::TLM_IGNORE_COMMAND, DATA, buf, 4), TLM_OK_RESPONSE);
    EXPECT_EQ(read_ok(i, DATA), 0x12345678u);
  });
}

TEST(RegisterBank, MissingDataPointerIsAGenericErrorWithOneLogLine) {
  Top top;
  top.run([&](RegisterInitiator& i) {
    const uint64_t before = warnings();
    EXPECT_EQ(i.access(TLM_WRITE_COMMAND, DATA, nullptr, 4), tlm::TLM_GENERIC_ERROR_RESPONSE);
    EXPECT_EQ(warnings(), before + 1);
    EXPECT_EQ(read_ok(i, DATA), 0x12345678u);
  });
}

TEST(RegisterBank, HardwareSideAccessKeepsReservedBitsZero) {
  Device dev("dev");
  vp::Register& ctrl = dev.regs.reg("CTRL");
  ctrl.set(0xffffffffu);
  EXPECT_EQ(ctrl.get(), ctrl.defined_mask());
  ctrl.set_field(CTRL_MODE, 1);
  EXPECT_EQ(ctrl.field(CTRL_MODE), 1u);
  EXPECT_EQ(ctrl.get(), CTRL_ENABLE | CTRL_START | (1u << 4) | CTRL_READY);
  ctrl.set_field(CTRL_MODE, 7); // wider than the field: truncated to it
  EXPECT_EQ(ctrl.field(CTRL_MODE), 3u);
  ctrl.clear_bits(CTRL_ENABLE | CTRL_START);
  EXPECT_EQ(ctrl.field(CTRL_ENABLE), 0u);
  EXPECT_EQ(ctrl.field(0), 0u);
  ctrl.reset();
  EXPECT_EQ(ctrl.get(), 0x120u);
  vp::Register& id = dev.regs.reg("ID");
  id.set_reset_value(0x1234); // e.g. geometry from the config
  dev.regs.reset();
  EXPECT_EQ(id.get(), 0x1234u);
  EXPECT_EQ(ctrl.get(), 0x120u);
}

/// Constructing a bank from `registers` throws std::invalid_argument mentioning `what`.
void expect_rejected(const std::vector<vp::RegisterSpec>& registers, const std::string& what) {
  const vp::RegisterBlockSpec block{"bad_regs", 0x40, registers.data(), registers.size()};
  try {
    vp::RegisterBank bank("bank", block);
    ADD_FAILURE() << "accepted a spec with " << what;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad_regs"), std::string::npos) << e.what();
  }
}

TEST(RegisterBank, InconsistentSpecsAreRejectedNamingTheRegister) {
  constexpr vp::FieldSpec OVERLAP[] = {{"A", 0, 4, Access::RW, false, 0},
                                       {"B", 3, 2, Access::RW, false, 0}};
  constexpr vp::FieldSpec WIDE[] = {{"W", 30, 4, Access::RW, false, 0}};
  constexpr vp::FieldSpec BIG_RESET[] = {{"R", 0, 2, Access::RW, false, 7}};
  constexpr vp::FieldSpec ONE[] = {{"F", 0, 8, Access::RW, false, 1}};
  expect_rejected({{"MIS", 2, 0, Access::RW, 1, 4, nullptr, 0, ""}}, "'MIS'");
  expect_rejected({{"OUT", 0x40, 0, Access::RW, 1, 4, nullptr, 0, ""}}, "outside the block");
  expect_rejected({{"ARR", 0x30, 0, Access::RW, 8, 4, nullptr, 0, ""}}, "outside the block");
  expect_rejected({{"X", 0, 0, Access::RW, 1, 4, nullptr, 0, ""},
                   {"Y", 0, 0, Access::RW, 1, 4, nullptr, 0, ""}},
                  "overlaps register 'X'");
  expect_rejected({{"F2", 0, 0, Access::RW, 1, 4, OVERLAP, 2, ""}}, "field 'B' overlaps");
  expect_rejected({{"F3", 0, 0, Access::RW, 1, 4, WIDE, 1, ""}}, "field 'W'");
  expect_rejected({{"F4", 0, 7, Access::RW, 1, 4, BIG_RESET, 1, ""}}, "field 'R' reset");
  expect_rejected({{"F5", 0, 2, Access::RW, 1, 4, ONE, 1, ""}}, "disagrees");
}

} // namespace
