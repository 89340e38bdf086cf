/// vp::RegisterLog: the line format (fields, values, responses) and a bank observed through a
/// real TLM socket: one line per bus access with time, cycle, initiator, register, fields and
/// response, and the same accesses as trace events; a bank without a log answers as before.

#include "tests/tlm/register_test_harness.h"
#include "tlm/initiator.h"
#include "tlm/register_bank.h"
#include "tlm/register_log.h"
#include "tlm/trace.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <systemc>

#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace {

using vp::Access;
using vp_test::RegisterInitiator;

constexpr vp::FieldSpec CTRL_FIELDS[] = {
    {"ENABLE", 0, 1, Access::RW, false, 0},
    {"START", 1, 1, Access::WO, true, 0},
    {"MODE", 4, 3, Access::RW, false, 0},
    {"LIMIT", 12, 20, Access::RW, false, 0},
};
constexpr vp::RegisterSpec REGISTERS[] = {
    {"ID", 0x00, 0x47525547, Access::RO, 1, 4, nullptr, 0, "identification"},
    {"CTRL", 0x08, 0, Access::RW, 1, 4, CTRL_FIELDS, std::size(CTRL_FIELDS), "control"},
    {"LUT", 0x10, 0, Access::RW, 2, 4, nullptr, 0, "array of two"},
};
constexpr vp::RegisterBlockSpec BLOCK = {"log_regs", 0x40, REGISTERS, std::size(REGISTERS)};

std::string out_path(const char* name) {
  return std::string(GRUG_BINARY_DIR) + "/tests/tlm/" + name;
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(f, line);)
    lines.push_back(line);
  return lines;
}

} // namespace

TEST(RegisterLog, FieldsAreDecodedWithTheirRegisterName) {
  const vp::Register ctrl(REGISTERS[1], 0, "test");
  EXPECT_EQ(vp::RegisterLog::format_fields(ctrl, 0x01230051),
            "CTRL.ENABLE=1 CTRL.START=0 CTRL.MODE=5 CTRL.LIMIT=0x1230");
  const vp::Register id(REGISTERS[0], 0, "test");
  EXPECT_EQ(vp::RegisterLog::format_fields(id, 0x47525547), ""); // no fields of its own
  static constexpr vp::FieldSpec WIDE[] = {{"ADDR", 0, 32, Access::RW, false, 0}};
  static constexpr vp::RegisterSpec BASE = {"BASE", 0,    0, Access::RW,      1,
                                            4,      WIDE, 1, "one wide field"};
  EXPECT_EQ(vp::RegisterLog::format_fields(vp::Register(BASE, 0, "test"), 0x90000000), "");
  static constexpr vp::FieldSpec NARROW[] = {{"CORES", 0, 16, Access::RO, false, 0}};
  static constexpr vp::RegisterSpec COUNT = {"NUM", 0, 0, Access::RO, 1, 4, NARROW, 1, "a count"};
  EXPECT_EQ(vp::RegisterLog::format_fields(vp::Register(COUNT, 0, "test"), 30), "NUM.CORES=30");
}

TEST(RegisterLog, LinesNameTimeCycleInitiatorRegisterValueAndResponse) {
  const vp::Register ctrl(REGISTERS[1], 0, "test");
  vp::RegisterLog::Access a;
  a.time_ps = 1234000;
  a.cycle = 1234;
  a.initiator = "host";
  a.block = "grug";
  a.is_write = true;
  a.reg = &ctrl;
  a.offset = 0x08;
  a.has_value = true;
  a.value = 1;
  EXPECT_EQ(vp::RegisterLog::format_line(a),
            "1234 ns cycle 1234 host grug write CTRL@0x008 0x00000001 CTRL.ENABLE=1 CTRL.START=0 "
            "CTRL.MODE=0 CTRL.LIMIT=0x0 OK");
  // A fraction of a ns, a read-only register, an error answer.
  const vp::Register id(REGISTERS[0], 0, "test");
  a.time_ps = 1500;
  a.cycle = 1;
  a.reg = &id;
  a.offset = 0;
  a.response = tlm::TLM_COMMAND_ERROR_RESPONSE;
  EXPECT_EQ(vp::RegisterLog::format_line(a),
            "1.500 ns cycle 1 host grug write ID@0x000 0x00000001 TLM_COMMAND_ERROR_RESPONSE "
            "(read-only register)");
  // A failed read has no value; no register at the offset; a byte access.
  a.is_write = false;
  a.has_value = false;
  a.reg = nullptr;
  a.offset = 0x3c;
  a.bytes = 1;
  a.initiator = "?";
  a.response = tlm::TLM_ADDRESS_ERROR_RESPONSE;
  EXPECT_EQ(vp::RegisterLog::format_line(a), "1.500 ns cycle 1 ? grug read ?@0x03c (1 byte) "
                                             "TLM_ADDRESS_ERROR_RESPONSE (no register there)");
}

TEST(RegisterLog, EveryBusAccessIsOneLineAndOneTraceEvent) {
  const std::string log_path = out_path("register_log.txt");
  const std::string trace_path = out_path("register_log_trace.json");
  {
    vp::Trace trace(trace_path);
    vp::RegisterBank bank("bank", BLOCK, sc_core::sc_time(2, sc_core::SC_NS));
    RegisterInitiator init("init");
    init.out.bind(bank.in);
    vp::RegisterLog log("log.registers_file", log_path, sc_core::sc_time(1, sc_core::SC_NS),
                        &trace);
    log.attach(bank, "test", 0x10002000);
    vp::InitiatorTag cpu("cpu0");
    init.script = [&](RegisterInitiator& i) {
      write_ok(i, 0x08, 0x00050001); // at 0 ns; each access waits for its 2 ns
      EXPECT_EQ(read_ok(i, 0x08), 0x00050001u);
      i.write(0x00, 7); // read-only: command error
      unsigned char byte = 0;
      i.access(tlm::TLM_READ_COMMAND, 0x00, &byte, 1); // burst error
      uint32_t v = 0;
      i.read(0x30, v); // no register: address error
      write_ok(i, 0x14, 9);
    };
    // The last access carries an initiator tag, as the router would set it.
    sc_core::sc_start();
    init.script = nullptr;
    tlm::tlm_generic_payload gp;
    uint32_t data = 3;
    gp.set_command(tlm::TLM_WRITE_COMMAND);
    gp.set_address(0x10);
    gp.set_data_ptr(reinterpret_cast<unsigned char*>(&data));
    gp.set_data_length(4);
    gp.set_streaming_width(4);
    vp::InitiatorTag::Scope who(gp, &cpu);
    sc_core::sc_time delay(500, sc_core::SC_PS);
    bank.b_transport(gp, delay);
    EXPECT_EQ(log.lines(), 7u);
    log.flush();
  }
  const std::vector<std::string> lines = lines_of(log_path);
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_EQ(lines[0], "0 ns cycle 0 ? test write CTRL@0x008 0x00050001 CTRL.ENABLE=1 CTRL.START=0 "
                      "CTRL.MODE=0 CTRL.LIMIT=0x50 OK");
  EXPECT_EQ(lines[1], "2 ns cycle 2 ? test read CTRL@0x008 0x00050001 CTRL.ENABLE=1 CTRL.START=0 "
                      "CTRL.MODE=0 CTRL.LIMIT=0x50 OK");
  EXPECT_EQ(lines[2], "4 ns cycle 4 ? test write ID@0x000 0x00000007 TLM_COMMAND_ERROR_RESPONSE "
                      "(read-only register)");
  EXPECT_EQ(lines[3], "6 ns cycle 6 ? test read ID@0x000 (1 byte) TLM_BURST_ERROR_RESPONSE (only "
                      "aligned 32-bit accesses)");
  EXPECT_EQ(lines[4],
            "8 ns cycle 8 ? test read ?@0x030 TLM_ADDRESS_ERROR_RESPONSE (no register there)");
  EXPECT_EQ(lines[5], "10 ns cycle 10 ? test write LUT[1]@0x014 0x00000009 OK");
  EXPECT_EQ(lines[6], "12.500 ns cycle 12 cpu0 test write LUT[0]@0x010 0x00000003 OK");

  std::ifstream f(trace_path);
  const auto doc = nlohmann::json::parse(f);
  std::vector<nlohmann::json> events;
  for (const auto& e : doc["traceEvents"])
    if (e["ph"] == "X")
      events.push_back(e);
  ASSERT_EQ(events.size(), 7u);
  EXPECT_EQ(events[0]["name"], "write CTRL");
  EXPECT_EQ(events[0]["dur"].get<double>(), 0.002); // the bank's latency, in us
  EXPECT_EQ(events[0]["args"]["fields"], "CTRL.ENABLE=1 CTRL.START=0 CTRL.MODE=0 CTRL.LIMIT=0x50");
  EXPECT_EQ(events[2]["args"]["response"], "TLM_COMMAND_ERROR_RESPONSE (read-only register)");
  EXPECT_EQ(events[6]["args"]["initiator"], "cpu0");
}
