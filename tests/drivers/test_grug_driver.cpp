/// The GrUG driver (firmware/drivers) on the platform: the firmware driver tests run on the
/// host core against the real GrUG unit through the core's accelerator port, and the unit's
/// statistics agree with what the firmware did. Also the port itself, on a stand-in unit.

#include "models/cpu/elf_image.h"
#include "models/grug/trav_if.h"
#include "models/host/host_core.h"
#include "models/platform/elf_run.h"
#include "tlm/memory.h"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

platform::ElfRunResult run(const std::string& name) {
  platform::ElfRunOptions o;
  o.elf_path = std::string(GRUG_BINARY_DIR) + "/firmware/tests/" + name + ".elf";
  o.config.set_from_string("host.max_instructions=20000000");
  o.config.set_from_string("uart.echo_stdout=false");
  return platform::run_elf(o);
}

uint64_t stat(const platform::ElfRunResult& r, const std::string& key) {
  EXPECT_TRUE(r.stats.contains(key)) << key;
  return r.stats.contains(key) ? r.stats.at(key).at("value").get<uint64_t>() : 0;
}

void expect_exit_zero(const platform::ElfRunResult& r) {
  ASSERT_EQ(r.stop, host::HostCore::Stop::EXIT) << (r.fault ? r.fault->to_string() : "");
  EXPECT_EQ(r.exit_code, 0) << "check " << r.exit_code << " failed: " << r.uart_text;
}

TEST(GrugDriver, OnTheRealUnit) {
  const platform::ElfRunResult r = run("test_grug_driver");
  expect_exit_zero(r);
  // Every grug.trav of the program reached the unit as a one-lane request; the last one, on
  // the disabled unit, is answered without entering the pipeline.
  const uint64_t travs = stat(r, "host.grug_trav");
  EXPECT_EQ(travs, 14u);
  EXPECT_EQ(stat(r, "grug.requests"), travs - 1);
  EXPECT_EQ(stat(r, "grug.rays"), travs - 1);
  // Errors: 3 out of range, 2 NaN, 1 infinity, 1 bus error, 1 refused enable.
  EXPECT_EQ(stat(r, "grug.errors"), 8u);
  EXPECT_EQ(stat(r, "grug.bus_errors"), 1u);
  EXPECT_EQ(stat(r, "host.interrupts"), 3u);
}

TEST(GrugDriver, ErrorPathsOnAFakeBlock) {
  expect_exit_zero(run("test_grug_driver_fake"));
}

/// A stand-in unit: records each request and answers bits(tmin) ^ 0x5a5a after 20 cycles.
struct RecordingUnit : sc_core::sc_module, grug::TravIf {
  std::vector<grug::TravRequest> requests;
  explicit RecordingUnit(const sc_core::sc_module_name& name) : sc_module(name) {}
  void trav(const grug::TravRequest& request, grug::TravResponse& response,
            sc_core::sc_time& delay) override {
    requests.push_back(request);
    response = grug::TravResponse{};
    uint32_t bits = 0;
    std::memcpy(&bits, &request.tmin[0], sizeof bits);
    response.group[0] = bits ^ 0x5a5au;
    delay += sc_core::sc_time(20, sc_core::SC_NS);
  }
};

/// A host core on plain memory, optionally with `unit` on its accelerator port.
void run_port_program(host::HostCore& core, vp::Memory& memory) {
  core.bus.bind(memory.in);
  core.load(std::make_shared<cpu::ElfImage>(cpu::ElfImage::load_file(
      std::string(GRUG_BINARY_DIR) + "/firmware/tests/test_grug_port.elf")));
  sc_core::sc_start();
}

vp::Memory::Params functional_memory() {
  vp::Memory::Params p;
  p.timed = false;
  return p;
}

TEST(HostGrugPort, SendsOneLaneRequestsAndWritesRd) {
  host::HostCore::Params params;
  params.max_instructions = 1'000'000;
  host::HostCore core("host", params);
  vp::Memory memory("memory", functional_memory());
  RecordingUnit unit("unit");
  core.grug_port.bind(unit);
  run_port_program(core, memory);
  ASSERT_EQ(core.stop_reason(), host::HostCore::Stop::EXIT)
      << (core.fault_report() ? core.fault_report()->to_string() : "");
  EXPECT_EQ(core.exit_code(), 0);
  ASSERT_EQ(unit.requests.size(), 2u);
  const float origins[2][3] = {{1, 2, 3}, {-1, -2, -3}};
  const float tmins[2] = {0.5f, 0.25f};
  for (size_t i = 0; i < 2; ++i) {
    const grug::TravRequest& q = unit.requests[i];
    EXPECT_EQ(q.lane_count, 1u);
    EXPECT_EQ(q.active_mask, 1u);
    EXPECT_EQ(q.source, 0u);
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(q.ray[0].origin[a], origins[i][a]);
      EXPECT_EQ(q.ray[0].direction[a], 4.0f + a);
    }
    EXPECT_EQ(q.tmin[0], tmins[i]);
  }
  EXPECT_EQ(core.ray_registers().origin[2], -3.0f);
  EXPECT_EQ(core.stats().to_json().at("host.grug_trav").at("value").get<uint64_t>(), 2u);
  // mcycle counts the two 20-cycle waits beyond the instructions' own cycle.
  EXPECT_EQ(core.hart().cycle(), core.hart().instret + 2 * 19);
}

TEST(HostGrugPort, UnboundPortMakesCustomZeroIllegal) {
  host::HostCore::Params params;
  params.max_instructions = 1'000'000;
  host::HostCore core("host", params);
  vp::Memory memory("memory", functional_memory());
  run_port_program(core, memory);
  ASSERT_EQ(core.stop_reason(), host::HostCore::Stop::FAULT);
  ASSERT_TRUE(core.fault_report());
  EXPECT_EQ(core.fault_report()->kind, "illegal instruction");
  EXPECT_EQ(core.fault_report()->tval & GRUG_INSN_SETO_MASK, GRUG_INSN_SETO_MATCH);
}

} // namespace
