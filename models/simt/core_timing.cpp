#include "models/simt/core_timing.h"

#include "models/grug_core/grug_isa.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <string>

namespace simt {

namespace {

using TC = cpu::TimingClass;

constexpr size_t idx(TC c) {
  return static_cast<size_t>(c);
}

} // namespace

TimingParams::TimingParams() {
  latency.fill(1);
  latency[idx(TC::MUL)] = 3;
  latency[idx(TC::DIV)] = 16;
  latency[idx(TC::FPU)] = 4;
  latency[idx(TC::FMA)] = 4;
  latency[idx(TC::FDIV)] = 12;
  latency[idx(TC::FSQRT)] = 12;
  latency[idx(TC::FCVT)] = 2;
  latency[idx(TC::FCMP)] = 2;
  latency[idx(TC::CUSTOM)] = 8; // grug.trav on a hash-cache hit: 2 + 5 + 1
}

TimingParams TimingParams::from_config(vp::Config& config, uint32_t issue_cycles) {
  TimingParams p;
  p.issue_cycles = issue_cycles;
  for (size_t c = 0; c < p.latency.size(); ++c) {
    if (c == idx(TC::LOAD) || c == idx(TC::FLOAD))
      continue; // the memory latency
    std::string name = cpu::timing_class_name(static_cast<TC>(c));
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    p.latency[c] = config.get<uint32_t>("simt.latency." + name, p.latency[c],
                                        "result latency in cycles of " + name +
                                            " instructions (timed SIMT mode)");
  }
  p.memory_latency =
      config.get<uint32_t>("simt.memory_latency", p.memory_latency,
                           "cycles from a warp load's issue to its data (timed SIMT mode; no L1)");
  return p;
}

namespace {

/// reg_use() written in place: a small struct assembled byte by byte and returned in a
/// register costs a store-forwarding stall per call.
void fill_reg_use(const cpu::Decoded& d, RegUse& u) {
  u = RegUse{{0, 0, 0}, 0, 0, false};
  if (d.op == cpu::Op::CUSTOM0) {
    // The GrUG instructions name f sources (docs/isa.md); the table's template is generic.
    const grug::DecodedInsn g = grug::decode_insn(d.raw);
    if (g.kind == grug::InsnKind::TRAV) {
      u.src[u.nsrc++] = static_cast<uint8_t>(32 + g.rs1);
      u.dst = g.rd;
      u.has_dst = g.rd != 0;
      return;
    }
    if (g.kind == grug::InsnKind::SET_ORIGIN || g.kind == grug::InsnKind::SET_DIRECTION) {
      u.src[0] = static_cast<uint8_t>(32 + g.rs1);
      u.src[1] = static_cast<uint8_t>(32 + g.rs2);
      u.src[2] = static_cast<uint8_t>(32 + g.rs3);
      u.nsrc = 3;
      return;
    }
  }
  // The operand template of the decode table, reduced once per operation to register roles:
  // source k is register field[k] (rs1, rs2, rs3) of bank[k] (0: x, 32: f).
  struct Roles {
    uint8_t field[3];
    uint8_t bank[3];
    uint8_t nsrc;
    char dst;
  };
  static const auto roles = [] {
    std::array<Roles, static_cast<size_t>(cpu::Op::COUNT)> t{}; // ILLEGAL included
    for (size_t i = 0; i < t.size(); ++i) {
      Roles& r = t[i];
      for (const char* p = cpu::insn_info(static_cast<cpu::Op>(i)).operands; p && *p; ++p) {
        uint8_t field = 0, bank = 0;
        switch (*p) {
        case 'D':
        case 'd':
          r.dst = *p;
          continue;
        case 'S': // x rs1 (also the base of 'o' and 'p' addresses)
        case 'o':
        case 'p':
          break;
        case 'T':
          field = 1;
          break;
        case 's':
          bank = 32;
          break;
        case 't':
          field = 1;
          bank = 32;
          break;
        case 'r':
          field = 2;
          bank = 32;
          break;
        default:
          continue;
        }
        if (r.nsrc < 3) {
          r.field[r.nsrc] = field;
          r.bank[r.nsrc] = bank;
          ++r.nsrc;
        }
      }
    }
    return t;
  }();
  const Roles& r = roles[static_cast<size_t>(d.op)];
  if (r.dst == 'D' && d.rd != cpu::X_SINK) {
    u.dst = d.rd;
    u.has_dst = true;
  } else if (r.dst == 'd') {
    u.dst = static_cast<uint8_t>(32 + d.rd);
    u.has_dst = true;
  }
  const uint8_t regs[3] = {d.rs1, d.rs2, d.rs3};
  for (unsigned k = 0; k < 3; ++k) // unused entries stay 0
    u.src[k] = k < r.nsrc ? static_cast<uint8_t>(regs[r.field[k]] + r.bank[k]) : 0;
  u.nsrc = r.nsrc;
  // Stores read their data register too ("t, p" for fsw, "T, p" for sw): covered above.
}

} // namespace

RegUse reg_use(const cpu::Decoded& d) {
  RegUse u;
  fill_reg_use(d, u);
  return u;
}

CoreTiming::UseTable::UseTable() : m_entries(size_t{1} << BITS) {}

void CoreTiming::UseTable::fill(Entry& e, const cpu::Decoded& d) {
  fill_reg_use(d, e.use);
  e.raw = d.raw;
  e.op = d.op;
}

CoreTiming::CoreTiming(const TimingParams& params, uint32_t warps, std::shared_ptr<UseTable> uses)
    : m_params(params), m_warps(warps),
      m_uses(uses ? std::move(uses) : std::make_shared<UseTable>()) {
  for (size_t i = 0; i < m_classes.size(); ++i)
    m_classes[i] = cpu::insn_info(static_cast<cpu::Op>(i)).timing;
}

void CoreTiming::start_warp(uint32_t warp, uint64_t at) {
  WarpState& w = m_warps[warp];
  w = WarpState{};
  w.next = at;
}

uint64_t CoreTiming::issue(uint32_t warp, const cpu::Decoded& d, unsigned transactions,
                           uint64_t result_cycles) {
  const vp::ReservationTimeline::Grant g = reserve(warp, earliest(warp, d));
  complete(warp, d, g, transactions, 0, result_cycles);
  return g.first;
}

} // namespace simt
