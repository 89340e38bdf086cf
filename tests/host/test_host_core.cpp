/// The host core on the platform: the project's instruction tests pass, faults are reported
/// with hart, pc, instruction and symbol, wfi sleeps until the interrupt, the instruction trace
/// has a line per retired instruction and per trap or interrupt.

#include "models/host/host_core.h"
#include "models/platform/elf_run.h"
#include "models/platform/platform.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "models/cpu/isa.h"

#include <elf.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace {

std::string firmware(const std::string& name) {
  return std::string(GRUG_BINARY_DIR) + "/firmware/tests/" + name + ".elf";
}

platform::ElfRunResult run(const std::string& name, uint64_t max_instructions = 10'000'000) {
  platform::ElfRunOptions o;
  o.elf_path = firmware(name);
  o.config.set_from_string("host.max_instructions=" + std::to_string(max_instructions));
  o.config.set_from_string("uart.echo_stdout=false");
  return platform::run_elf(o);
}

void expect_passes(const std::string& name) {
  const platform::ElfRunResult r = run(name);
  ASSERT_EQ(r.stop, host::HostCore::Stop::EXIT) << (r.fault ? r.fault->to_string() : "");
  EXPECT_EQ(r.exit_code, 0) << name << ": check " << r.exit_code << " failed";
  EXPECT_GT(r.instructions, 10u);
}

TEST(HostFirmware, Rv32im) {
  expect_passes("test_rv32im");
}
TEST(HostFirmware, FloatingPoint) {
  expect_passes("test_fp");
}
TEST(HostFirmware, CsrsAndTraps) {
  expect_passes("test_traps");
}

TEST(HostFirmware, PrintfOnUartAndTohostExit) {
  const platform::ElfRunResult r = run("test_hello");
  ASSERT_EQ(r.stop, host::HostCore::Stop::EXIT);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.uart_text, "hello 42 grug 3.25\n");
  EXPECT_EQ(r.stats.at("host.instructions").at("value").get<uint64_t>(), r.instructions);
}

TEST(HostFirmware, ResetSequenceTrapsIntoTheNextInstructionWithoutMret) {
  const platform::ElfRunResult r = run("test_reset_csrs");
  ASSERT_EQ(r.stop, host::HostCore::Stop::EXIT) << (r.fault ? r.fault->to_string() : "");
  EXPECT_EQ(r.exit_code, 0) << r.uart_text;
  EXPECT_EQ(r.uart_text, "reset sequence: 4 CSR writes trapped, PMP reads 0\n");
  // satp, medeleg, mideleg, mnstatus and the ecall: each taken, none a fault.
  EXPECT_EQ(r.stats.at("host.traps").at("value").get<uint64_t>(), 5u);
}

// Error responses from a target (not only unmapped addresses) count in bus.host.errors.
TEST(HostFirmware, TargetErrorResponsesCountInTheBusStats) {
  const platform::ElfRunResult r = run("test_bus_errors");
  ASSERT_EQ(r.stop, host::HostCore::Stop::EXIT) << (r.fault ? r.fault->to_string() : "");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.stats.at("bus.host.errors").at("value").get<uint64_t>(), 2u);
  EXPECT_EQ(r.stats.at("host.traps").at("value").get<uint64_t>(), 2u);
}

TEST(HostFaults, IllegalInstructionReport) {
  const platform::ElfRunResult r = run("fault_illegal");
  ASSERT_EQ(r.stop, host::HostCore::Stop::FAULT);
  ASSERT_TRUE(r.fault);
  EXPECT_EQ(r.fault->kind, "illegal instruction");
  EXPECT_EQ(r.fault->core, "host hart 0");
  EXPECT_EQ(r.fault->where, "write_hartid+0x4");
  EXPECT_EQ(r.fault->disasm, "csrrw zero, mhartid, zero");
  EXPECT_EQ(r.fault->tval, 0xf1401073u);
  const std::string text = r.fault->to_string();
  EXPECT_NE(text.find("mtvec = 0"), std::string::npos) << text;
}

TEST(HostFaults, UnmappedLoadReport) {
  const platform::ElfRunResult r = run("fault_load");
  ASSERT_TRUE(r.fault);
  EXPECT_EQ(r.fault->kind, "load access fault");
  EXPECT_EQ(r.fault->tval, 0x20000000u);
  EXPECT_EQ(r.fault->where.rfind("main+", 0), 0u) << r.fault->where;
  EXPECT_NE(r.fault->detail.find("unmapped"), std::string::npos) << r.fault->detail;
}

// A handler that traps at its first instruction cannot make progress: after the ecall the
// illegal word at bad_handler traps into itself, host.max_repeated_traps times in a row.
TEST(HostFaults, RepeatedTrapIsARunaway) {
  const platform::ElfRunResult r = run("fault_double");
  ASSERT_EQ(r.stop, host::HostCore::Stop::FAULT);
  ASSERT_TRUE(r.fault);
  EXPECT_EQ(r.fault->kind, "illegal instruction");
  EXPECT_EQ(r.fault->where, "bad_handler");
  EXPECT_NE(r.fault->detail.find("runaway: the same trap (mcause 2) at this pc taken 1000 times"),
            std::string::npos)
      << r.fault->detail;
  // The ecall and 999 illegal-instruction traps were taken; the 1000th stops the run.
  EXPECT_EQ(r.stats.at("host.traps").at("value").get<uint64_t>(), 1000u);
}

TEST(HostFaults, RepeatedTrapLimitIsAConfigKey) {
  platform::ElfRunOptions o;
  o.elf_path = firmware("fault_double");
  o.config.set_from_string("host.max_repeated_traps=3");
  o.config.set_from_string("uart.echo_stdout=false");
  const platform::ElfRunResult r = platform::run_elf(o);
  ASSERT_TRUE(r.fault);
  EXPECT_NE(r.fault->detail.find("taken 3 times in a row"), std::string::npos) << r.fault->detail;
  EXPECT_EQ(r.stats.at("host.traps").at("value").get<uint64_t>(), 3u);
}

TEST(HostFaults, RunawayStopsAtTheLimit) {
  const platform::ElfRunResult r = run("fault_runaway", 50'000);
  EXPECT_EQ(r.stop, host::HostCore::Stop::LIMIT);
  EXPECT_EQ(r.instructions, 50'000u);
  ASSERT_TRUE(r.fault);
  EXPECT_EQ(r.fault->kind, "instruction limit reached");
  EXPECT_EQ(r.fault->where.rfind("main", 0), 0u) << r.fault->where;
}

/// A hand-made ELF: 12 bytes of code at 0x80000000 (EXIT <- 7 through sim-control, then spin)
/// in one PT_LOAD whose p_memsz is 1.5 GiB, the rest zero-filled bss.
std::string write_huge_bss_elf() {
  const uint32_t code[] = {
      0x100002b7u, // lui t0, 0x10000 (sim-control)
      0x00700313u, // li t1, 7
      0x0062a223u, // sw t1, 4(t0) (EXIT)
      0x0000006fu, // j .
  };
  Elf32_Ehdr eh{};
  std::memcpy(eh.e_ident, ELFMAG, SELFMAG);
  eh.e_ident[EI_CLASS] = ELFCLASS32;
  eh.e_ident[EI_DATA] = ELFDATA2LSB;
  eh.e_ident[EI_VERSION] = EV_CURRENT;
  eh.e_type = ET_EXEC;
  eh.e_machine = EM_RISCV;
  eh.e_version = EV_CURRENT;
  eh.e_entry = 0x80000000u;
  eh.e_phoff = sizeof(Elf32_Ehdr);
  eh.e_ehsize = sizeof(Elf32_Ehdr);
  eh.e_phentsize = sizeof(Elf32_Phdr);
  eh.e_phnum = 1;
  Elf32_Phdr ph{};
  ph.p_type = PT_LOAD;
  ph.p_offset = sizeof(Elf32_Ehdr) + sizeof(Elf32_Phdr);
  ph.p_vaddr = ph.p_paddr = 0x80000000u;
  ph.p_filesz = sizeof(code);
  ph.p_memsz = 0x60000000u; // 1.5 GiB
  ph.p_flags = PF_R | PF_W | PF_X;
  ph.p_align = 4;
  const std::string path = std::string(GRUG_BINARY_DIR) + "/tests/host/huge_bss.elf";
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(&eh), sizeof(eh));
  out.write(reinterpret_cast<const char*>(&ph), sizeof(ph));
  out.write(reinterpret_cast<const char*>(code), sizeof(code));
  return path;
}

// Loading a zero-filled segment allocates no memory pages: the run touches one 64 KiB page
// (its code), not the 24576 of the 1.5 GiB bss.
TEST(HostCore, HugeBssAllocatesNoPages) {
  platform::ElfRunOptions o;
  o.elf_path = write_huge_bss_elf();
  const platform::ElfRunResult r = platform::run_elf(o);
  ASSERT_EQ(r.stop, host::HostCore::Stop::EXIT) << (r.fault ? r.fault->to_string() : "");
  EXPECT_EQ(r.exit_code, 7);
  EXPECT_EQ(r.stats.at("memory.pages").at("value").get<double>(), 1.0);
}

/// Raises the external interrupt line at 10 us.
SC_MODULE(IrqSource) {
  sc_core::sc_signal<bool> line{"line"};
  SC_CTOR(IrqSource) {
    SC_THREAD(raise);
  }
  void raise() {
    wait(10, sc_core::SC_US);
    line.write(true);
  }
};

TEST(HostCore, WfiSleepsUntilTheInterrupt) {
  auto elf = std::make_shared<cpu::ElfImage>(cpu::ElfImage::load_file(firmware("test_interrupt")));
  vp::Config config;
  vp::StatGroup stats("");
  platform::Platform soc("platform", config, stats);
  host::HostCore& core = soc.host;
  IrqSource irq("irq");
  core.irq_in.bind(irq.line);
  soc.load_host_program(elf);
  sc_core::sc_start();
  ASSERT_EQ(core.stop_reason(), host::HostCore::Stop::EXIT)
      << (core.fault_report() ? core.fault_report()->to_string() : "");
  EXPECT_EQ(core.exit_code(), 0);
  EXPECT_GE(sc_core::sc_time_stamp(), sc_core::sc_time(10, sc_core::SC_US));
  EXPECT_LT(core.instructions(), 2000u); // it slept rather than spun
}

/// The lines of a trace file.
std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    lines.push_back(line);
  return lines;
}

TEST(HostTrace, OneLinePerRetiredInstructionAndPerTrap) {
  const std::string path = testing::TempDir() + "host_trace_traps.txt";
  platform::ElfRunOptions o;
  o.elf_path = firmware("test_traps");
  o.config.set_from_string("uart.echo_stdout=false");
  o.config.set_from_string("host.trace=" + path);
  const platform::ElfRunResult r = platform::run_elf(o);
  ASSERT_EQ(r.stop, host::HostCore::Stop::EXIT);
  ASSERT_EQ(r.exit_code, 0);
  const std::vector<std::string> lines = read_lines(path);

  // (Parsed by hand: std::regex trips GCC 12's -Wmaybe-uninitialized under the asan preset.)
  uint64_t n = 0, traps = 0, stores = 0, luis = 0;
  uint32_t next_pc = cpu::ElfImage::load_file(o.elf_path).entry(); // where the next line runs
  bool sequential = true; // the previous line falls through to next_pc
  for (const std::string& line : lines) {
    unsigned at = 0, cause = 0, tval = 0, handler = 0;
    int end = 0;
    if (std::sscanf(line.c_str(), "# trap at 0x%8x: %*[^(](mcause %u), tval 0x%8x; handler 0x%8x%n",
                    &at, &cause, &tval, &handler, &end) == 4 &&
        static_cast<size_t>(end) == line.size()) {
      ++traps;
      sequential = false; // the handler runs next
      continue;
    }
    unsigned long long index = 0;
    unsigned pc = 0, word = 0;
    int text_at = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%llu 0x%8x (0x%8x) %n", &index, &pc, &word, &text_at), 3)
        << line;
    EXPECT_EQ(index, ++n) << line;
    EXPECT_EQ(line.substr(text_at - 24, 24), fmt::format("0x{:08x} (0x{:08x}) ", pc, word))
        << line; // eight hex digits each
    if (sequential) {
      EXPECT_EQ(pc, next_pc) << line;
    }
    const cpu::Decoded d = cpu::decode(word);
    const std::string text = line.substr(static_cast<size_t>(text_at));
    const std::string disasm = cpu::disassemble(d, pc);
    EXPECT_EQ(text.substr(0, disasm.size()), disasm) << line;
    const cpu::TimingClass tc = cpu::insn_info(d.op).timing;
    sequential = tc != cpu::TimingClass::BRANCH && tc != cpu::TimingClass::JUMP &&
                 tc != cpu::TimingClass::SYSTEM;
    next_pc = pc + 4;
    if (d.op == cpu::Op::LUI && d.rd != cpu::X_SINK) { // the written value, from the word alone
      ++luis;
      EXPECT_EQ(text, fmt::format("{}  {} <- 0x{:08x}", disasm, cpu::x_reg_name(d.rd),
                                  word & 0xfffff000u));
    }
    unsigned addr = 0, value = 0;
    int used = 0;
    const size_t mem = text.rfind("  mem 0x");
    if (d.flags & cpu::DECODED_STORE) {
      ++stores;
      ASSERT_NE(mem, std::string::npos) << line;
      EXPECT_EQ(std::sscanf(text.c_str() + mem, "  mem 0x%8x <- 0x%x%n", &addr, &value, &used), 2)
          << line;
      EXPECT_EQ(mem + static_cast<size_t>(used), text.size()) << line;
    }
    if (d.flags & cpu::DECODED_LOAD) {
      ASSERT_NE(mem, std::string::npos) << line;
      EXPECT_EQ(std::sscanf(text.c_str() + mem, "  mem 0x%8x%n", &addr, &used), 1) << line;
      EXPECT_EQ(mem + static_cast<size_t>(used), text.size()) << line;
    }
  }
  EXPECT_EQ(n, r.instructions);
  EXPECT_EQ(traps, r.stats.at("host.traps").at("value").get<uint64_t>());
  EXPECT_GE(traps, 5u);
  EXPECT_GT(stores, 0u);
  EXPECT_GT(luis, 0u);
}

TEST(HostTrace, AFaultEndsTheTrace) {
  const std::string path = testing::TempDir() + "host_trace_fault.txt";
  platform::ElfRunOptions o;
  o.elf_path = firmware("fault_illegal");
  o.config.set_from_string("host.trace=" + path);
  const platform::ElfRunResult r = platform::run_elf(o);
  ASSERT_EQ(r.stop, host::HostCore::Stop::FAULT);
  const std::vector<std::string> lines = read_lines(path);
  ASSERT_EQ(lines.size(), r.instructions + 1);
  EXPECT_EQ(lines.back(), "# trap at 0x80000060: illegal instruction (mcause 2), tval 0xf1401073; "
                          "not handled: the run stops");
  EXPECT_EQ(r.fault->pc, 0x80000060u);
}

TEST(HostTrace, AnUncreatableFileIsAConfigError) {
  platform::ElfRunOptions o;
  o.elf_path = firmware("test_hello");
  o.config.set_from_string("host.trace=" + testing::TempDir() + "no/such/folder/trace.txt");
  try {
    platform::run_elf(o);
    FAIL() << "no error";
  } catch (const vp::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("host.trace"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no/such/folder"), std::string::npos) << e.what();
  }
}

TEST(HostTrace, InterruptLine) {
  const std::string path = testing::TempDir() + "host_trace_irq.txt";
  auto elf = std::make_shared<cpu::ElfImage>(cpu::ElfImage::load_file(firmware("test_interrupt")));
  vp::Config config;
  config.set_from_string("host.trace=" + path);
  vp::StatGroup stats("");
  {
    platform::Platform soc("platform", config, stats);
    IrqSource irq("irq");
    soc.host.irq_in.bind(irq.line);
    soc.load_host_program(elf);
    sc_core::sc_start();
    ASSERT_EQ(soc.host.stop_reason(), host::HostCore::Stop::EXIT);
  } // (the trace is complete once the core is gone)
  const std::vector<std::string> lines = read_lines(path);
  const auto interrupt = [](const std::string& l) {
    unsigned at = 0, handler = 0;
    int end = 0;
    return std::sscanf(l.c_str(), "# interrupt at 0x%8x: mcause 0x8000000b; handler 0x%8x%n", &at,
                       &handler, &end) == 2 &&
           static_cast<size_t>(end) == l.size();
  };
  EXPECT_EQ(std::count_if(lines.begin(), lines.end(), interrupt), 1);
}

TEST(HostCore, ParamsFromConfig) {
  vp::Config config;
  config.set_from_string("host.quantum_ns=250");
  config.set_from_string("host.max_instructions=1234");
  const auto p = host::HostCore::Params::from_config(config, sc_core::sc_time(2, sc_core::SC_NS));
  EXPECT_EQ(p.quantum, sc_core::sc_time(250, sc_core::SC_NS));
  EXPECT_EQ(p.max_instructions, 1234u);
  EXPECT_EQ(p.clock_period, sc_core::sc_time(2, sc_core::SC_NS));
  EXPECT_EQ(p.trace_path, "");
  vp::Config bad;
  bad.set_from_string("host.quantum_ns=0");
  EXPECT_THROW(host::HostCore::Params::from_config(bad, sc_core::sc_time(1, sc_core::SC_NS)),
               vp::ConfigError);
}

} // namespace
