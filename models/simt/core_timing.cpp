#include "models/simt/core_timing.h"

#include "models/grug/grug_isa.h"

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

RegUse reg_use(const cpu::Decoded& d) {
  RegUse u{{0, 0, 0}, 0, 0, false};
  if (d.op == cpu::Op::CUSTOM0) {
    // The GrUG instructions name f sources (docs/isa.md); the table's template is generic.
    const grug::DecodedInsn g = grug::decode_insn(d.raw);
    if (g.kind == grug::InsnKind::TRAV) {
      u.src[u.nsrc++] = static_cast<uint8_t>(32 + g.rs1);
      u.dst = g.rd;
      u.has_dst = g.rd != 0;
      return u;
    }
    if (g.kind == grug::InsnKind::SET_ORIGIN || g.kind == grug::InsnKind::SET_DIRECTION) {
      u.src[0] = static_cast<uint8_t>(32 + g.rs1);
      u.src[1] = static_cast<uint8_t>(32 + g.rs2);
      u.src[2] = static_cast<uint8_t>(32 + g.rs3);
      u.nsrc = 3;
      return u;
    }
  }
  // The operand template of the decode table, reduced once per operation to register roles.
  struct Roles {
    char src[3];
    uint8_t nsrc;
    char dst;
  };
  static const auto roles = [] {
    std::array<Roles, static_cast<size_t>(cpu::Op::COUNT) + 1> t{};
    for (size_t i = 0; i < t.size(); ++i) {
      Roles& r = t[i];
      for (const char* p = cpu::insn_info(static_cast<cpu::Op>(i)).operands; p && *p; ++p) {
        switch (*p) {
        case 'D':
        case 'd':
          r.dst = *p;
          break;
        case 'S':
        case 'o':
        case 'p':
        case 'T':
        case 's':
        case 't':
        case 'r':
          if (r.nsrc < 3)
            r.src[r.nsrc++] = *p;
          break;
        default:
          break;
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
  for (unsigned k = 0; k < r.nsrc; ++k) {
    switch (r.src[k]) {
    case 'T':
      u.src[u.nsrc++] = d.rs2;
      break;
    case 's':
      u.src[u.nsrc++] = static_cast<uint8_t>(32 + d.rs1);
      break;
    case 't':
      u.src[u.nsrc++] = static_cast<uint8_t>(32 + d.rs2);
      break;
    case 'r':
      u.src[u.nsrc++] = static_cast<uint8_t>(32 + d.rs3);
      break;
    default: // 'S', 'o', 'p': x rs1
      u.src[u.nsrc++] = d.rs1;
      break;
    }
  }
  // Stores read their data register too ("t, p" for fsw, "T, p" for sw): covered above.
  return u;
}

CoreTiming::CoreTiming(const TimingParams& params, uint32_t warps)
    : m_params(params), m_warps(warps) {}

void CoreTiming::start_warp(uint32_t warp, uint64_t at) {
  WarpState& w = m_warps[warp];
  w = WarpState{};
  w.next = at;
}

uint64_t CoreTiming::earliest(uint32_t warp, const cpu::Decoded& d) const {
  const WarpState& w = m_warps[warp];
  const RegUse u = reg_use(d);
  uint64_t t = w.next;
  for (unsigned i = 0; i < u.nsrc; ++i)
    t = std::max(t, w.ready[u.src[i]]);
  return t;
}

vp::ReservationTimeline::Grant CoreTiming::reserve(uint32_t warp, uint64_t earliest) {
  const vp::ReservationTimeline::Grant g = m_port.reserve(earliest, m_params.issue_cycles);
  m_warps[warp].next = g.end;
  return g;
}

uint64_t CoreTiming::complete(uint32_t warp, const cpu::Decoded& d,
                              const vp::ReservationTimeline::Grant& g, unsigned transactions,
                              uint64_t mem_done, uint64_t result_cycles) {
  WarpState& w = m_warps[warp];
  const cpu::TimingClass tc = cpu::insn_info(d.op).timing;
  uint64_t done = g.end - 1 + m_params.latency[idx(tc)];
  if (tc == TC::LOAD || tc == TC::FLOAD)
    done = mem_done ? std::max(mem_done, g.end)
                    : g.end - 1 + m_params.memory_latency + (transactions ? transactions - 1 : 0);
  if (result_cycles)
    done = g.end - 1 + result_cycles;
  const RegUse u = reg_use(d);
  if (u.has_dst)
    w.ready[u.dst] = done;
  m_finish = std::max({m_finish, done, g.end, mem_done});
  return done;
}

uint64_t CoreTiming::issue(uint32_t warp, const cpu::Decoded& d, unsigned transactions,
                           uint64_t result_cycles) {
  const vp::ReservationTimeline::Grant g = reserve(warp, earliest(warp, d));
  complete(warp, d, g, transactions, 0, result_cycles);
  return g.first;
}

} // namespace simt
