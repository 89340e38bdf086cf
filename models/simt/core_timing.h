#pragma once
/// Timing of one SIMT core, consuming the functional warp instructions (STYLE.md 6): an
/// issue port (one warp instruction per issue_cycles = ceil(warp_size / lanes) cycles, a
/// vp::ReservationTimeline, so an instruction whose operands are ready fills a slot left by a
/// stalled warp: latency hiding), in-order issue per warp, and a per-warp scoreboard of
/// x/f destination registers with latencies by timing class (loads: the memory latency plus
/// one cycle per extra coalesced transaction).

#include "models/cpu/isa.h"
#include "tlm/config.h"
#include "tlm/reservation.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

namespace simt {

struct TimingParams {
  uint32_t issue_cycles = 2; ///< ceil(warp_size / lanes)
  std::array<uint32_t, static_cast<size_t>(cpu::TimingClass::COUNT)> latency{};
  uint32_t memory_latency = 100; ///< unloaded global-memory load, cycles

  TimingParams();
  /// Declares and reads simt.latency.<class> and simt.memory_latency.
  static TimingParams from_config(vp::Config& config, uint32_t issue_cycles);
};

/// Registers an instruction reads and writes, from the decode table's operand template:
/// index r for x r, 32 + r for f r.
struct RegUse {
  uint8_t src[3];
  uint8_t nsrc;
  uint8_t dst;
  bool has_dst;
};
RegUse reg_use(const cpu::Decoded& d);

class CoreTiming {
public:
  /// reg_use() of instruction words, in a direct-mapped table: a kernel's working set of
  /// distinct words is small, and the cores of a cluster run the same ones (share one).
  class UseTable {
  public:
    UseTable();
    const RegUse& get(const cpu::Decoded& d) {
      Entry& e = m_entries[(d.raw * 0x9e3779b1u) >> (32 - BITS)];
      if (e.raw != d.raw || e.op != d.op)
        fill(e, d);
      return e.use;
    }

  private:
    struct Entry {
      uint32_t raw = 0;
      cpu::Op op = cpu::Op::COUNT; // COUNT: empty
      RegUse use{};
    };
    static constexpr unsigned BITS = 10;
    void fill(Entry& e, const cpu::Decoded& d);
    std::vector<Entry> m_entries;
  };

  /// `uses`: a table shared with other cores (nullptr: an own one).
  CoreTiming(const TimingParams& params, uint32_t warps, std::shared_ptr<UseTable> uses = nullptr);

  /// A warp starts (new threads) no earlier than cycle `at`: its scoreboard is clear.
  void start_warp(uint32_t warp, uint64_t at);
  /// The earliest cycle `warp` may issue `d`: in order after its previous instruction, with
  /// its source registers ready (the issue port aside).
  uint64_t earliest(uint32_t warp, const cpu::Decoded& d) const {
    const WarpState& w = m_warps[warp];
    const RegUse& u = use(d);
    uint64_t t = w.next;
    for (unsigned i = 0; i < u.nsrc; ++i)
      t = std::max(t, w.ready[u.src[i]]);
    return t;
  }
  /// Reserves the issue port for one warp instruction of `warp` at or after `earliest`, in the
  /// first free cycles (the port's gaps included).
  vp::ReservationTimeline::Grant reserve(uint32_t warp, uint64_t earliest) {
    if (__builtin_expect(m_in_order, 0))
      throw std::logic_error("CoreTiming::reserve: the port is issued in order");
    const vp::ReservationTimeline::Grant g = m_port.reserve(earliest, m_params.issue_cycles);
    m_warps[warp].next = g.end;
    return g;
  }
  /// Reserves the issue port for one warp instruction of `warp` at `start` >= port_end(): a
  /// core that issues in cycle order (the cluster's picker), for which the port is one counter
  /// (the grant reserve(warp, start) gives there, without keeping busy intervals). A port is
  /// issued either this way or through reserve() (std::logic_error when mixed).
  vp::ReservationTimeline::Grant reserve_in_order(uint32_t warp, uint64_t start) {
    if (__builtin_expect(start < m_in_order_end || m_port.live_intervals() != 0, 0))
      throw std::logic_error("CoreTiming::reserve_in_order: before the port's end");
    m_in_order = true;
    m_in_order_end = start + m_params.issue_cycles;
    m_in_order_busy += m_params.issue_cycles;
    m_warps[warp].next = m_in_order_end;
    return {start, m_in_order_end};
  }
  /// Writes the result time of `d` issued in `grant`: the latency table's, a load's
  /// `load_done` when not 0 (the memory's answer), else the memory latency plus one cycle per
  /// extra transaction; `result_cycles` when not 0 (an accelerator). `mem_done` (a store's
  /// last write) only extends finish_cycle(). Returns the cycle the result is ready.
  uint64_t complete(uint32_t warp, const cpu::Decoded& d, const vp::ReservationTimeline::Grant& g,
                    unsigned transactions, uint64_t mem_done = 0, uint64_t result_cycles = 0) {
    using TC = cpu::TimingClass;
    WarpState& w = m_warps[warp];
    const TC tc = timing_class(d.op);
    uint64_t done = g.end - 1 + m_params.latency[static_cast<size_t>(tc)];
    if (tc == TC::LOAD || tc == TC::FLOAD)
      done = mem_done ? std::max(mem_done, g.end)
                      : g.end - 1 + m_params.memory_latency + (transactions ? transactions - 1 : 0);
    if (result_cycles)
      done = g.end - 1 + result_cycles;
    const RegUse& u = use(d);
    if (u.has_dst)
      w.ready[u.dst] = done;
    m_finish = std::max({m_finish, done, g.end, mem_done});
    return done;
  }
  /// earliest() + reserve() + complete() of warp instruction `d` of `warp` with `transactions`
  /// coalesced memory transactions (table latency); returns the cycle it starts issuing.
  /// `result_cycles`, when not 0, replaces the table latency (an accelerator's answer time).
  uint64_t issue(uint32_t warp, const cpu::Decoded& d, unsigned transactions,
                 uint64_t result_cycles = 0);
  /// The timing class of `op` (the issue's table, by operation).
  cpu::TimingClass timing_class(cpu::Op op) const { return m_classes[static_cast<size_t>(op)]; }
  /// When everything issued so far has completed (results written).
  uint64_t finish_cycle() const { return m_finish; }
  /// When `warp` can issue its next instruction at the earliest (in-order).
  uint64_t warp_next(uint32_t warp) const { return m_warps[warp].next; }
  uint64_t busy_cycles() const { return m_port.busy_cycles() + m_in_order_busy; }
  /// One past the last reserved issue cycle (issue in time order: the port's next free cycle).
  uint64_t port_end() const { return m_in_order ? m_in_order_end : m_port.last_end(); }

private:
  struct WarpState {
    uint64_t next = 0;
    uint64_t ready[64] = {};
  };
  const RegUse& use(const cpu::Decoded& d) const { return m_uses->get(d); }
  const TimingParams& m_params;
  vp::ReservationTimeline m_port;
  bool m_in_order = false;     // issued through reserve_in_order() (m_port unused)
  uint64_t m_in_order_end = 0; // then: one past the last reserved cycle
  uint64_t m_in_order_busy = 0;
  std::vector<WarpState> m_warps;
  std::shared_ptr<UseTable> m_uses;
  std::array<cpu::TimingClass, static_cast<size_t>(cpu::Op::COUNT)> m_classes{}; // by operation
  uint64_t m_finish = 0;
};

} // namespace simt
