/// The register flow's single source of truth: the C++ tables (tools/rdl/export_cpp.py) that
/// build the models' banks agree with the firmware's PeakRDL C headers, register by register
/// and field by field, and a bank built from them reads its reset values over a socket.

#include "firmware/include/generated/grug_regs.h"
#include "firmware/include/generated/irq_controller_regs.h"
#include "firmware/include/generated/sim_control_regs.h"
#include "firmware/include/generated/simt_regs.h"
#include "firmware/include/generated/uart_regs.h"
#include "models/grug/generated/grug_regs.h"
#include "models/platform/generated/irq_controller_regs.h"
#include "models/platform/generated/sim_control_regs.h"
#include "models/platform/generated/uart_regs.h"
#include "models/simt/generated/simt_regs.h"
#include "tests/tlm/register_test_harness.h"
#include "tlm/register_bank.h"

#include <gtest/gtest.h>

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace {

namespace gr = grug::grug_regs;

/// One field as the C header spells it and as the C++ table spells it.
struct FieldPair {
  const char* name;
  size_t reg_index;
  uint32_t c_mask, c_lsb, c_reset;
  uint32_t cpp_mask, cpp_lsb;
};

#define GRUG_FIELD(R, F)                                                                           \
  FieldPair {                                                                                      \
#R "." #F, gr::R##_INDEX, GRUG_REGS__##R##__##F##_bm, GRUG_REGS__##R##__##F##_bp,              \
        GRUG_REGS__##R##__##F##_reset, gr::R##_##F##_MASK, gr::R##_##F##_LSB                       \
  }

const std::vector<FieldPair> GRUG_FIELDS = {
    GRUG_FIELD(ID, ID),
    GRUG_FIELD(VERSION, MINOR),
    GRUG_FIELD(VERSION, MAJOR),
    GRUG_FIELD(CTRL, ENABLE),
    GRUG_FIELD(CTRL, SOFT_RESET),
    GRUG_FIELD(INT_ENABLE, RANGE),
    GRUG_FIELD(INT_ENABLE, NAN_INF),
    GRUG_FIELD(INT_ENABLE, CONFIG_INVALID),
    GRUG_FIELD(INT_ENABLE, BUS_ERROR),
    GRUG_FIELD(CONFIG, GRID_LOG2),
    GRUG_FIELD(CONFIG, ENTRY_BYTES),
    GRUG_FIELD(CONFIG, CELL_ORDER),
    GRUG_FIELD(HASH_TABLE_BASE, ADDR),
    GRUG_FIELD(GROUP_TABLE_BASE, ADDR),
    GRUG_FIELD(STATUS, BUSY),
    GRUG_FIELD(STATUS, ENABLED),
    GRUG_FIELD(STATUS, IRQ),
    GRUG_FIELD(ERROR, RANGE),
    GRUG_FIELD(ERROR, NAN_INF),
    GRUG_FIELD(ERROR, CONFIG_INVALID),
    GRUG_FIELD(ERROR, BUS_ERROR),
    GRUG_FIELD(CACHE_CTRL, INVALIDATE),
    GRUG_FIELD(CACHE_SIZE, BYTES),
    GRUG_FIELD(CACHE_WAYS, WAYS),
    GRUG_FIELD(CACHE_LINE, BYTES),
    GRUG_FIELD(PERF_CTRL, CLEAR),
    GRUG_FIELD(PERF_REQUESTS, COUNT),
    GRUG_FIELD(PERF_RAYS, COUNT),
    GRUG_FIELD(PERF_CACHE_HITS, COUNT),
    GRUG_FIELD(PERF_CACHE_MISSES, COUNT),
    GRUG_FIELD(PERF_STALL_CYCLES, COUNT),
    GRUG_FIELD(PERF_ERRORS, COUNT),
};

/// Register name -> offset in the C header's struct.
#define C_OFFSET(T, R)                                                                             \
  { #R, offsetof(T, R) }

const std::map<std::string, size_t> GRUG_C_OFFSETS = {
    C_OFFSET(grug_regs_t, ID),
    C_OFFSET(grug_regs_t, VERSION),
    C_OFFSET(grug_regs_t, CTRL),
    C_OFFSET(grug_regs_t, INT_ENABLE),
    C_OFFSET(grug_regs_t, CONFIG),
    C_OFFSET(grug_regs_t, HASH_TABLE_BASE),
    C_OFFSET(grug_regs_t, GROUP_TABLE_BASE),
    C_OFFSET(grug_regs_t, STATUS),
    C_OFFSET(grug_regs_t, ERROR),
    C_OFFSET(grug_regs_t, CACHE_CTRL),
    C_OFFSET(grug_regs_t, CACHE_SIZE),
    C_OFFSET(grug_regs_t, CACHE_WAYS),
    C_OFFSET(grug_regs_t, CACHE_LINE),
    C_OFFSET(grug_regs_t, PERF_CTRL),
    C_OFFSET(grug_regs_t, PERF_REQUESTS),
    C_OFFSET(grug_regs_t, PERF_RAYS),
    C_OFFSET(grug_regs_t, PERF_CACHE_HITS),
    C_OFFSET(grug_regs_t, PERF_CACHE_MISSES),
    C_OFFSET(grug_regs_t, PERF_STALL_CYCLES),
    C_OFFSET(grug_regs_t, PERF_ERRORS),
};

/// Every register of `block` sits where the C struct puts it, and the struct covers them all.
void expect_offsets_match(const vp::RegisterBlockSpec& block,
                          const std::map<std::string, size_t>& c_offsets, size_t c_size) {
  EXPECT_EQ(block.num_registers, c_offsets.size()) << block.name;
  for (size_t i = 0; i < block.num_registers; ++i) {
    const vp::RegisterSpec& r = block.registers[i];
    const auto it = c_offsets.find(r.name);
    ASSERT_NE(it, c_offsets.end()) << block.name << "." << r.name << " missing in the C header";
    EXPECT_EQ(r.offset, it->second) << block.name << "." << r.name;
  }
  EXPECT_EQ(block.size, c_size) << block.name << ": C struct size";
}

TEST(GeneratedRegisters, GrugTableMatchesTheFirmwareHeaderFieldByField) {
  expect_offsets_match(gr::BLOCK, GRUG_C_OFFSETS, sizeof(grug_regs_t));
  std::vector<uint32_t> c_reset(gr::BLOCK.num_registers, 0);
  size_t cpp_fields = 0;
  for (size_t i = 0; i < gr::BLOCK.num_registers; ++i)
    cpp_fields += gr::BLOCK.registers[i].num_fields;
  EXPECT_EQ(GRUG_FIELDS.size(), cpp_fields) << "a field exists on one side only";
  for (const FieldPair& f : GRUG_FIELDS) {
    EXPECT_EQ(f.c_mask, f.cpp_mask) << f.name;
    EXPECT_EQ(f.c_lsb, f.cpp_lsb) << f.name;
    c_reset[f.reg_index] |= f.c_reset << f.c_lsb;
  }
  for (size_t i = 0; i < gr::BLOCK.num_registers; ++i)
    EXPECT_EQ(gr::BLOCK.registers[i].reset, c_reset[i]) << gr::BLOCK.registers[i].name;
  // Spot checks of values the driver depends on.
  EXPECT_EQ(gr::ID_RESET, 0x47525547u);
  EXPECT_EQ(gr::CONFIG_RESET,
            (9u << GRUG_REGS__CONFIG__GRID_LOG2_bp) | (4u << GRUG_REGS__CONFIG__ENTRY_BYTES_bp));
  EXPECT_EQ(gr::CACHE_SIZE_RESET, 65536u);
}

TEST(GeneratedRegisters, PlatformAndSimtTablesMatchTheFirmwareHeaders) {
  expect_offsets_match(simt::simt_regs::BLOCK,
                       {C_OFFSET(simt_regs_t, ID), C_OFFSET(simt_regs_t, VERSION),
                        C_OFFSET(simt_regs_t, ENTRY_PC), C_OFFSET(simt_regs_t, ARG_PTR),
                        C_OFFSET(simt_regs_t, THREAD_COUNT), C_OFFSET(simt_regs_t, CTRL),
                        C_OFFSET(simt_regs_t, STATUS), C_OFFSET(simt_regs_t, FAULT_INFO),
                        C_OFFSET(simt_regs_t, FAULT_PC), C_OFFSET(simt_regs_t, IRQ_ENABLE),
                        C_OFFSET(simt_regs_t, IRQ_STATUS), C_OFFSET(simt_regs_t, NUM_CORES),
                        C_OFFSET(simt_regs_t, NUM_WARPS), C_OFFSET(simt_regs_t, WARP_SIZE),
                        C_OFFSET(simt_regs_t, NUM_LANES)},
                       sizeof(simt_regs_t));
  expect_offsets_match(platform::sim_control_regs::BLOCK,
                       {C_OFFSET(sim_control_regs_t, ID), C_OFFSET(sim_control_regs_t, EXIT),
                        C_OFFSET(sim_control_regs_t, SCRATCH)},
                       sizeof(sim_control_regs_t));
  expect_offsets_match(platform::uart_regs::BLOCK,
                       {C_OFFSET(uart_regs_t, TXDATA), C_OFFSET(uart_regs_t, STATUS)},
                       sizeof(uart_regs_t));
  expect_offsets_match(
      platform::irq_controller_regs::BLOCK,
      {C_OFFSET(irq_controller_regs_t, RAW), C_OFFSET(irq_controller_regs_t, PENDING),
       C_OFFSET(irq_controller_regs_t, ENABLE), C_OFFSET(irq_controller_regs_t, ACK)},
      sizeof(irq_controller_regs_t));
  namespace sc = platform::sim_control_regs;
  EXPECT_EQ(sc::SCRATCH_COUNT * sc::SCRATCH_STRIDE, sizeof(sim_control_regs_t::SCRATCH));
  EXPECT_EQ(simt::simt_regs::IRQ_STATUS_DONE_MASK, SIMT_REGS__IRQ_STATUS__DONE_bm);
  EXPECT_EQ(platform::irq_controller_regs::PENDING_GRUG_MASK,
            IRQ_CONTROLLER_REGS__PENDING__GRUG_bm);
  EXPECT_EQ(platform::uart_regs::STATUS_RESET,
            UART_REGS__STATUS__TX_READY_reset << UART_REGS__STATUS__TX_READY_bp);
}

TEST(GeneratedRegisters, EveryGeneratedBlockBuildsABank) {
  const vp::RegisterBlockSpec* blocks[] = {
      &gr::BLOCK, &simt::simt_regs::BLOCK, &platform::sim_control_regs::BLOCK,
      &platform::uart_regs::BLOCK, &platform::irq_controller_regs::BLOCK};
  for (const vp::RegisterBlockSpec* b : blocks) {
    vp::RegisterBank bank(sc_core::sc_gen_unique_name(b->name), *b);
    for (size_t i = 0; i < b->num_registers; ++i) {
      const vp::RegisterSpec& r = b->registers[i];
      EXPECT_EQ(bank.reg(i).offset(), r.offset) << b->name << "." << r.name;
      EXPECT_EQ(bank.reg(r.name).get(), r.reset) << b->name << "." << r.name;
      EXPECT_EQ(bank.find(r.offset), &bank.reg(i)) << b->name << "." << r.name;
    }
  }
}

TEST(GeneratedRegisters, GrugBankAnswersTheFirmwareHeaderOverASocket) {
  vp::RegisterBank bank("grug_regs", gr::BLOCK);
  vp_test::RegisterInitiator init("init");
  init.out.bind(bank.in);
  init.script = [&](vp_test::RegisterInitiator& i) {
    EXPECT_EQ(read_ok(i, offsetof(grug_regs_t, ID)), GRUG_REGS__ID__ID_reset);
    EXPECT_EQ(read_ok(i, offsetof(grug_regs_t, CONFIG)),
              (GRUG_REGS__CONFIG__GRID_LOG2_reset << GRUG_REGS__CONFIG__GRID_LOG2_bp) |
                  (GRUG_REGS__CONFIG__ENTRY_BYTES_reset << GRUG_REGS__CONFIG__ENTRY_BYTES_bp));
    EXPECT_EQ(read_ok(i, offsetof(grug_regs_t, CACHE_WAYS)), GRUG_REGS__CACHE_WAYS__WAYS_reset);
    // Access rules from the RDL: RO identification, W1C errors, any-write-clears counters.
    EXPECT_EQ(i.write(offsetof(grug_regs_t, ID), 0), tlm::TLM_COMMAND_ERROR_RESPONSE);
    EXPECT_EQ(i.write(offsetof(grug_regs_t, STATUS), 0), tlm::TLM_COMMAND_ERROR_RESPONSE);
    bank.reg(gr::ERROR_INDEX).set(GRUG_REGS__ERROR__RANGE_bm | GRUG_REGS__ERROR__BUS_ERROR_bm);
    write_ok(i, offsetof(grug_regs_t, ERROR), GRUG_REGS__ERROR__RANGE_bm);
    EXPECT_EQ(read_ok(i, offsetof(grug_regs_t, ERROR)), GRUG_REGS__ERROR__BUS_ERROR_bm);
    bank.reg(gr::PERF_RAYS_INDEX).set(1234);
    EXPECT_EQ(read_ok(i, offsetof(grug_regs_t, PERF_RAYS)), 1234u);
    write_ok(i, offsetof(grug_regs_t, PERF_RAYS), 0xffffffffu);
    EXPECT_EQ(read_ok(i, offsetof(grug_regs_t, PERF_RAYS)), 0u);
    write_ok(i, offsetof(grug_regs_t, CTRL), GRUG_REGS__CTRL__SOFT_RESET_bm);
    EXPECT_EQ(read_ok(i, offsetof(grug_regs_t, CTRL)), 0u) << "SOFT_RESET is a write-only pulse";
    uint32_t v = 0;
    EXPECT_EQ(i.read(0x24, v), tlm::TLM_ADDRESS_ERROR_RESPONSE) << "reserved hole";
    EXPECT_EQ(i.read(sizeof(grug_regs_t), v), tlm::TLM_ADDRESS_ERROR_RESPONSE) << "past the end";
  };
  sc_core::sc_start();
}

} // namespace
