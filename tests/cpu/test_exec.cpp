/// exec() on plain HartStates: the same Decoded runs on several lanes' states (as a SIMT
/// warp does), traps leave the state untouched, memory goes through the interface.

#include "models/cpu/csr.h"
#include "models/cpu/decode_cache.h"
#include "models/cpu/exec.h"
#include "models/cpu/trap.h"

#include <algorithm>
#include <gtest/gtest.h>

#include <array>
#include <vector>

namespace {

/// 4 KiB of memory at 0x1000 that records every access (as a coalescer would see them).
struct RecordingMemory {
  std::array<uint8_t, 4096> bytes{};
  std::vector<uint32_t> addresses;
  template <typename T>
  cpu::MemStatus load(uint32_t a, T& v) {
    if (a < 0x1000 || a + sizeof(T) > 0x2000)
      return cpu::MemStatus::FAULT;
    addresses.push_back(a);
    std::memcpy(&v, &bytes[a - 0x1000], sizeof(T));
    return cpu::MemStatus::OK;
  }
  template <typename T>
  cpu::MemStatus store(uint32_t a, T v) {
    if (a < 0x1000 || a + sizeof(T) > 0x2000)
      return cpu::MemStatus::FAULT;
    addresses.push_back(a);
    std::memcpy(&bytes[a - 0x1000], &v, sizeof(T));
    return cpu::MemStatus::OK;
  }
};

TEST(Exec, OneDecodedManyLanes) {
  const cpu::Decoded add = cpu::decode(0x00b50533u); // add a0, a0, a1
  const cpu::Decoded bne = cpu::decode(0x00b51463u); // bne a0, a1, +8
  const cpu::Decoded lw = cpu::decode(0x00052603u);  // lw a2, 0(a0)
  RecordingMemory mem;
  std::array<cpu::HartState, 4> lanes;
  for (uint32_t i = 0; i < lanes.size(); ++i) {
    lanes[i].pc = 0x100;
    lanes[i].x[10] = 0x1000 + 4 * i;
    lanes[i].x[11] = i == 2 ? 0 : 4;
  }
  for (auto& s : lanes)
    EXPECT_EQ(cpu::exec(lw, s, mem).event, cpu::Event::NONE);
  EXPECT_EQ(mem.addresses, (std::vector<uint32_t>{0x1000, 0x1004, 0x1008, 0x100c}));
  for (auto& s : lanes)
    cpu::exec(add, s, mem);
  EXPECT_EQ(lanes[1].x[10], 0x1008u);
  EXPECT_EQ(lanes[2].x[10], 0x1008u);
  // Divergence: lane-dependent next pc from the same branch.
  EXPECT_EQ(cpu::exec(bne, lanes[0], mem).next_pc, 0x108u);
  lanes[3].x[11] = lanes[3].x[10];
  EXPECT_EQ(cpu::exec(bne, lanes[3], mem).next_pc, 0x104u);
}

TEST(Exec, TrapsReportCauseAndLeaveRegisters) {
  RecordingMemory mem;
  cpu::HartState s;
  s.pc = 0x200;
  s.x[10] = 0x3000;
  const cpu::ExecResult r = cpu::exec(cpu::decode(0x00052603u), s, mem); // lw a2, 0(a0)
  EXPECT_EQ(r.event, cpu::Event::TRAP);
  EXPECT_EQ(r.cause, cpu::Exception::LOAD_ACCESS);
  EXPECT_EQ(r.tval, 0x3000u);
  EXPECT_EQ(s.x[12], 0u);
  s.x[10] = 0x1002;
  EXPECT_EQ(cpu::exec(cpu::decode(0x00052603u), s, mem).cause, cpu::Exception::LOAD_MISALIGNED);
  // FP with mstatus.FS = Off is illegal.
  EXPECT_EQ(cpu::exec(cpu::decode(0x00b57553u), s, mem).cause, cpu::Exception::ILLEGAL_INSN);
  // Trap entry.
  s.mtvec = 0x400;
  s.mstatus = cpu::mstatus::MIE;
  cpu::enter_trap(s, 2, 0x1234);
  EXPECT_EQ(s.pc, 0x400u);
  EXPECT_EQ(s.mepc, 0x200u);
  EXPECT_EQ(s.mstatus & (cpu::mstatus::MIE | cpu::mstatus::MPIE), cpu::mstatus::MPIE);
  EXPECT_TRUE(s.in_trap);
  EXPECT_FALSE(cpu::exception_unhandled(s)); // a second one before mret is taken too
  s.pc = 0x400;
  const cpu::ExecResult m = cpu::exec(cpu::decode(0x30200073u), s, mem); // mret
  EXPECT_EQ(m.next_pc, 0x200u);
  EXPECT_EQ(s.mstatus & cpu::mstatus::MIE, cpu::mstatus::MIE);
  EXPECT_FALSE(s.in_trap);
  s.mtvec = 0;
  EXPECT_TRUE(cpu::exception_unhandled(s)); // no handler
}

// An M-mode-only hart with no PMP entries: the PMP CSRs are WARL read-only zero (no trap);
// the supervisor and delegation CSRs and mnstatus do not exist (illegal instruction).
TEST(Csr, PmpIsReadOnlyZeroAndAbsentCsrsAreIllegal) {
  cpu::HartState s;
  for (uint32_t num : {0x3a0u, 0x3a3u, 0x3afu, 0x3b0u, 0x3bfu, 0x3efu}) {
    EXPECT_TRUE(cpu::csr_write(s, num, 0xffffffffu)) << std::hex << num;
    uint32_t v = 1;
    EXPECT_TRUE(cpu::csr_read(s, num, v)) << std::hex << num;
    EXPECT_EQ(v, 0u) << std::hex << num;
  }
  for (uint32_t num : {0x180u, 0x302u, 0x303u, 0x744u, 0x3f0u}) {
    uint32_t v = 0;
    EXPECT_FALSE(cpu::csr_read(s, num, v)) << std::hex << num;
    EXPECT_FALSE(cpu::csr_write(s, num, 0)) << std::hex << num;
  }
}

TEST(Exec, DivisionEdgeCases) {
  RecordingMemory mem;
  cpu::HartState s;
  s.x[11] = 0x80000000u;
  s.x[12] = static_cast<uint32_t>(-1);
  cpu::exec(cpu::decode(0x02c5c533u), s, mem); // div a0, a1, a2
  EXPECT_EQ(s.x[10], 0x80000000u);
  cpu::exec(cpu::decode(0x02c5e533u), s, mem); // rem a0, a1, a2
  EXPECT_EQ(s.x[10], 0u);
  s.x[12] = 0;
  cpu::exec(cpu::decode(0x02c5d533u), s, mem); // divu a0, a1, a2
  EXPECT_EQ(s.x[10], 0xffffffffu);
  cpu::exec(cpu::decode(0x02c5f533u), s, mem); // remu a0, a1, a2
  EXPECT_EQ(s.x[10], 0x80000000u);
}

TEST(DecodeCache, DecodesOncePerPageAndFollowsStores) {
  std::vector<uint32_t> words(2048, 0x00150513u); // addi a0, a0, 1
  unsigned fetches = 0;
  cpu::DecodeCache cache(0x1000, 0x2000, [&](uint32_t a, uint32_t& w) {
    ++fetches;
    w = words[(a - 0x1000) / 4];
    return true;
  });
  const cpu::Decoded* d = cache.lookup(0x1004);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->op, cpu::Op::ADDI);
  EXPECT_EQ(fetches, 1024u);
  EXPECT_EQ(cache.lookup(0x1ffc), d + 1022); // same page: no new decode
  EXPECT_EQ(fetches, 1024u);
  EXPECT_EQ(cache.lookup(0x3000), nullptr); // outside the covered range
  // A store into a decoded page re-decodes that word; one elsewhere does nothing.
  words[1] = 0x02b50533u; // mul a0, a0, a1
  cache.on_store(0x1006, 2);
  EXPECT_EQ(cache.lookup(0x1004)->op, cpu::Op::MUL);
  EXPECT_FALSE(cache.is_code(0x2000));
  cache.on_store(0x2000, 4);
  EXPECT_EQ(fetches, 1025u);
}

/// sequential_run() against a count of the words up to the next control-flow or CSR word (at
/// most MAX_RUN), and the decoded entry's copy of it.
void expect_runs_match_a_scan(cpu::DecodeCache& cache, const std::vector<uint32_t>& words,
                              uint32_t base) {
  const uint32_t per_page = cpu::DecodeCache::PAGE_SIZE / 4;
  for (uint32_t i = 0; i < words.size(); ++i) {
    uint32_t n = 0;
    for (uint32_t j = i; j < words.size() && j / per_page == i / per_page; ++j, ++n) {
      const cpu::TimingClass t = cpu::insn_info(cpu::decode(words[j]).op).timing;
      if (t == cpu::TimingClass::BRANCH || t == cpu::TimingClass::JUMP ||
          t == cpu::TimingClass::SYSTEM || t == cpu::TimingClass::CSR ||
          t == cpu::TimingClass::CUSTOM)
        break;
    }
    const cpu::Decoded* d = cache.lookup(base + 4 * i);
    ASSERT_NE(d, nullptr);
    n = std::min(n, cpu::DecodeCache::MAX_RUN);
    ASSERT_EQ(cache.sequential_run(base + 4 * i), n) << "word " << i;
    ASSERT_EQ(d->run, n) << "word " << i;
  }
}

TEST(DecodeCache, SequentialRunsEndAtControlFlowCsrAndPageEnds) {
  std::vector<uint32_t> words(2048, 0x00150513u); // addi a0, a0, 1
  words[5] = 0x00b50463u;                         // beq a0, a1, +8
  words[9] = 0x300025f3u;                         // csrr a1, mstatus
  words[10] = 0x0000000bu;                        // custom0
  words[11] = 0x00008067u;                        // ret
  words[12] = 0x00000073u;                        // ecall
  words[13] = 0xffffffffu;                        // illegal
  words[20] = 0x00002007u;                        // flw ft0, 0(zero): sequential
  words[21] = 0x00a02023u;                        // sw a0, 0(zero): sequential
  const uint32_t base = 0x1000;
  cpu::DecodeCache cache(base, 0x2000, [&](uint32_t a, uint32_t& w) {
    w = words[(a - base) / 4];
    return true;
  });
  expect_runs_match_a_scan(cache, words, base);
  EXPECT_EQ(cache.sequential_run(base), 5u);
  EXPECT_EQ(cache.sequential_run(base + 4 * 1023), 1u); // the last word of its page
  EXPECT_EQ(cache.sequential_run(base + 4 * 22), cpu::DecodeCache::MAX_RUN); // 1002 words
  // Stores rewrite runs: a branch cuts the run before it, a removed one joins two runs.
  words[3] = 0xfe000ee3u; // beq zero, zero, -4
  cache.on_store(base + 12, 4);
  words[5] = 0x00150513u;
  cache.on_store(base + 20, 4);
  words[1000] = 0x0000006fu; // j .
  cache.on_store(base + 4000, 4);
  expect_runs_match_a_scan(cache, words, base);
  EXPECT_EQ(cache.sequential_run(base + 16), 5u);
}

} // namespace
