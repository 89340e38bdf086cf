#include "models/simt/simt_cluster.h"

#include <fmt/format.h>

#include <algorithm>

// The timed driver of the cluster (params.timed): every core issues in cycle order through its
// CoreTiming (core_timing.h), the cores taking turns in passes of simt.interleave_cycles.

namespace simt {

uint64_t SimtCluster::run_timed(uint64_t until, uint64_t budget, bool& window_done) {
  TimedPass p{warp_env(), budget, m_mem.lane_accesses()};
  window_done = true;
  // Passes over the cores, each to the end of an interleaving window of
  // simt.interleave_cycles past the earliest cycle any core can issue next: no core runs
  // further ahead of another than that, so the shared resources see the cores' requests
  // nearly in time order (exactly at 1). Each pass starts at the next core (round robin): the
  // core that runs first in a pass takes the shared resources' free cycles first, and rotating
  // spreads that advantage evenly.
  while (m_state == State::RUNNING) {
    const uint64_t span = m_params.interleave_cycles;
    const uint64_t end =
        m_pass_from >= until || until - m_pass_from <= span ? until : m_pass_from + span;
    uint64_t next = NO_THREADS; // the earliest cycle a core issues at after this pass
    bool complete = true;
    for (uint32_t i = 0; i < m_params.cores && m_state == State::RUNNING; ++i) {
      const uint32_t c = (m_first_core + i) % m_params.cores;
      uint64_t core_next = NO_THREADS;
      if (!run_core_timed(c, end, p, core_next)) {
        complete = false;
        break;
      }
      next = std::min(next, core_next);
    }
    if (!complete) {
      window_done = false; // out of budget: the next call resumes this pass
      break;
    }
    m_first_core = (m_first_core + 1) % m_params.cores;
    m_pass_from = next;
    if (end >= until || next >= until)
      break;
  }
  account(p.issued, p.lanes, p.transactions, p.divergences, p.accesses0);
  return p.issued;
}

bool SimtCluster::run_core_timed(uint32_t c, uint64_t until, TimedPass& p, uint64_t& core_next) {
  const WarpEnv& env = p.env;
  const uint64_t limit = m_params.max_instructions;
  const auto nfunc = static_cast<uint32_t>(m_fn_warp.size() - 1);
  const int32_t* prof_func = m_prof_func.data();
  const size_t prof_words = m_prof_func.size();
  uint64_t* fn_warp = m_fn_warp.data();
  uint64_t* fn_lane = m_fn_lane.data();
  const uint32_t nwarps = m_params.warps_per_core;
  SimtCore& core = *m_cores[c];
  m_memory.set_source(c);
  CoreTiming& timing = m_timing[c];
  uint64_t* next = &m_next_issue[size_t{c} * nwarps];
  uint32_t rr = m_rr[c]; // kept in locals for the loop, written back after it
  bool settle_all = m_settle_all[c] != 0;
  bool in_budget = true;
  StepResult r; // each step's
  for (;;) {
    if (p.issued >= p.budget) {
      in_budget = false;
      break;
    }
    // Only the warp picked last (every warp after a launch) has no issue cycle yet: a
    // warp's cycle depends on its own state alone.
    const auto settle = [&](uint32_t wi) {
      if (next[wi] != NOT_READY)
        return;
      Warp& w = core.warp(wi);
      uint32_t pc = 0, mask = 0;
      const cpu::Decoded* d = nullptr;
      next[wi] = w.done()                        ? NO_THREADS
                 : w.peek(env, pc, mask, d) && d ? timing.earliest(wi, *d)
                                                 : timing.warp_next(wi);
    };
    if (settle_all) {
      for (uint32_t wi = 0; wi < nwarps; ++wi)
        settle(wi);
      settle_all = false;
    } else {
      settle(rr);
    }
    // The warp that can issue first (ties: round robin after the last one picked, so the
    // scan runs from rr + 1 to the end, then from 0 to rr).
    uint32_t pick = nwarps;
    uint64_t best = NO_THREADS;
    const auto scan = [&](uint32_t from, uint32_t to) __attribute__((always_inline)) {
      for (uint32_t wi = from; wi < to; ++wi) {
        const uint64_t v = next[wi];
        const bool earlier = v < best; // select, not branch: the winner is unpredictable
        best = earlier ? v : best;
        pick = earlier ? wi : pick;
      }
    };
    scan(rr + 1, nwarps);
    scan(0, rr + 1);
    if (pick == nwarps)
      break; // the core has no live warp
    const uint64_t start = std::max(best, timing.port_end());
    if (start >= until) {
      core_next = start;
      break;
    }
    Warp& w = core.warp(pick);
    if (limit && m_kernel.warp_instructions + p.issued >= limit) {
      stop_at_limit(w);
      break;
    }
    rr = pick;
    next[pick] = NOT_READY;
    if (__builtin_expect(m_event_trace != nullptr, 0) && start > timing.port_end())
      trace_stall(c, timing.port_end(), start);
    // This core issues in cycle order: its port is one counter.
    const vp::ReservationTimeline::Grant g = timing.reserve_in_order(pick, start);
    w.step(env, g.end - 1, r);
    if (r.kind == StepResult::Kind::FAULT) {
      stop_with_fault(w, r);
      break;
    }
    if (r.kind == StepResult::Kind::ISSUED) {
      const uint64_t ready =
          timing.complete(pick, *r.insn, g, r.transactions, r.mem_done, r.accel_cycles);
      const cpu::TimingClass tc = timing.timing_class(r.op);
      if (tc == cpu::TimingClass::LOAD || tc == cpu::TimingClass::FLOAD) {
        ++m_kernel.loads;
        m_kernel.load_latency_cycles += ready - (g.end - 1);
      }
      const auto active = lanes_in(r.mask);
      ++p.issued;
      p.lanes += active;
      p.transactions += r.transactions;
      p.divergences += r.diverged;
      const uint32_t off = (r.pc - m_prof_base) / 4;
      const int32_t f = off < prof_words ? prof_func[off] : -1;
      const uint32_t fi = f < 0 ? nfunc : static_cast<uint32_t>(f);
      ++fn_warp[fi];
      fn_lane[fi] += active;
      if (r.exited)
        m_completions.insert(m_completions.end(), size_t{lanes_in(r.exited)}, g.first);
      if (m_trace)
        trace_step(w, r, m_kernel.warp_instructions + p.issued, &g.first);
    }
    if (w.done())
      retire(w);
  }
  m_rr[c] = rr;
  m_settle_all[c] = settle_all;
  return in_budget;
}

void SimtCluster::trace_stall(uint32_t core, uint64_t idle, uint64_t start) {
  if (idle == 0 || start - idle < m_event_stall_cycles || core >= m_event_tracks.size())
    return; // the first issue of a launch, or a short gap
  const uint64_t at = m_event_origin_ps + idle * m_event_cycle_ps;
  const vp::InitiatorTag* tag = core < m_event_tags.size() ? m_event_tags[core] : nullptr;
  if (m_event_trace->wants(at, tag))
    m_event_trace->slice(m_event_tracks[core], "stall", at, (start - idle) * m_event_cycle_ps, tag,
                         fmt::format("\"cycles\":{}", start - idle));
}

} // namespace simt
