#include "models/simt/warp.h"

#include "firmware/include/simt.h"
#include "models/cpu/exec.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <stdexcept>
#include <type_traits>

namespace simt {

namespace {

constexpr uint8_t RA = 1;
constexpr uint8_t SP = 2;
constexpr uint8_t A0 = 10;

unsigned lowest(uint32_t mask) {
  return static_cast<unsigned>(__builtin_ctz(mask));
}

} // namespace

Warp::Warp(uint32_t core, uint32_t warp, uint32_t warp_size, uint32_t first_slot)
    : m_core(core), m_warp(warp), m_warp_size(warp_size), m_first_slot(first_slot),
      m_lanes(warp_size) {
  m_stack.reserve(64);
}

void Warp::launch(uint32_t entry, uint32_t arg, uint32_t stack_top, uint32_t first_thread,
                  uint32_t mask) {
  m_first_thread = first_thread;
  m_live = mask;
  m_exit_pending = 0;
  m_selected = false;
  m_ret_mask = 0;
  m_ret_n = 0;
  m_fp.valid = false;
  for (uint32_t l = 0; l < m_warp_size; ++l) {
    cpu::HartState& s = m_lanes[l];
    s.reset(entry, first_thread + l);
    s.x[A0] = arg;
    s.x[SP] = stack_top;
    s.csr_ext = this;
  }
  m_stack.clear();
  if (mask)
    m_stack.push_back({entry, RPC_NONE, mask, 0, 0});
}

void Warp::make_lane_list(uint32_t mask) {
  m_list.mask = mask;
  m_list.n = 0;
  for (uint32_t m = mask; m; m &= m - 1) {
    m_list.lane[m_list.n] = static_cast<uint8_t>(lowest(m));
    m_list.slot[m_list.n] = m_first_slot + lowest(m);
    m_list.state[m_list.n++] = &m_lanes[lowest(m)];
  }
}

void Warp::flush_instret() {
  if (m_ret_n)
    for (uint32_t m = m_ret_mask; m; m &= m - 1)
      m_lanes[lowest(m)].instret += m_ret_n;
  m_ret_n = 0;
}

bool Warp::read_csr(const cpu::HartState& s, uint32_t csr, uint32_t& value) {
  const auto lane = static_cast<uint32_t>(&s - m_lanes.data());
  switch (csr) {
  case SIMT_CSR_THREAD_ID:
    value = m_first_thread + lane;
    return true;
  case SIMT_CSR_LANE_ID:
    value = lane;
    return true;
  case SIMT_CSR_WARP_ID:
    value = m_warp;
    return true;
  case SIMT_CSR_CORE_ID:
    value = m_core;
    return true;
  case SIMT_CSR_THREAD_COUNT:
    value = m_env ? m_env->thread_count : 0;
    return true;
  case SIMT_CSR_WARP_SIZE:
    value = m_warp_size;
    return true;
  case SIMT_CSR_NUM_CORES:
    value = m_env ? m_env->cores : 0;
    return true;
  case SIMT_CSR_NUM_WARPS:
    value = m_env ? m_env->warps_per_core : 0;
    return true;
  case SIMT_CSR_ACTIVE_MASK:
    value = m_exec_mask;
    return true;
  case SIMT_CSR_EXIT:
    value = 0;
    return true;
  default:
    return false;
  }
}

bool Warp::write_csr(cpu::HartState& s, uint32_t csr, uint32_t /*value*/) {
  if (csr != SIMT_CSR_EXIT)
    return false;
  m_exit_pending |= 1u << (&s - m_lanes.data());
  return true;
}

bool Warp::select_ipdom(const WarpEnv& env, uint32_t& pc, uint32_t& mask, const cpu::Decoded*& d) {
  for (;;) {
    if (m_stack.empty())
      return false;
    Entry& t = m_stack.back();
    // Lanes at their reconvergence point (in the frame that pushed it) rejoin the entry below.
    if (t.mask == 0 || (t.pc == t.rpc && t.depth == t.rpc_depth)) {
      m_stack.pop_back();
      continue;
    }
    d = env.dcache.lookup(t.pc);
    // Reconvergence at the function exit: lanes that reach a return in the frame wait there.
    if (d && t.rpc == RPC_RETURN && t.depth == t.rpc_depth && m_stack.size() > 1 && is_return(*d)) {
      // The reconvergence entry is the nearest one below still waiting for its return pc
      // (siblings in between have real pcs); it resumes at this ret.
      const uint32_t at = t.pc;
      m_stack.pop_back();
      for (size_t k = m_stack.size(); k-- > 0;)
        if (m_stack[k].pc == PC_AT_RETURN) {
          m_stack[k].pc = at;
          break;
        }
      continue;
    }
    pc = t.pc;
    mask = t.mask;
    return true;
  }
}

bool Warp::select_minsp_pc(const WarpEnv& env, uint32_t& pc, uint32_t& mask,
                           const cpu::Decoded*& d) {
  if (!m_live)
    return false;
  // Each lane's priority as one number, sp above pc (a lane that is not live has the largest):
  // the selection is the live lanes of the least. Two passes without branches (which lane wins
  // is unpredictable).
  uint64_t key[32];
  uint64_t best = ~uint64_t{0};
  for (uint32_t l = 0; l < m_warp_size; ++l) {
    const cpu::HartState& s = m_lanes[l];
    const uint64_t k = ((m_live >> l) & 1) ? uint64_t{s.x[SP]} << 32 | s.pc : ~uint64_t{0};
    key[l] = k;
    best = std::min(best, k);
  }
  mask = 0;
  for (uint32_t l = 0; l < m_warp_size; ++l)
    mask |= uint32_t{key[l] == best} << l;
  mask &= m_live;
  pc = static_cast<uint32_t>(best);
  d = env.dcache.lookup(pc);
  return true;
}

uint32_t Warp::minsp_pc_run_bound(uint32_t pc, uint32_t mask) const {
  const uint32_t sp = m_lanes[lowest(mask)].x[SP];
  uint32_t nearest = 0xffffffffu; // (the selection's pc is below every other lane's with its sp)
  for (uint32_t m = m_live & ~mask; m; m &= m - 1) {
    const cpu::HartState& s = m_lanes[lowest(m)];
    if (s.x[SP] == sp)
      nearest = std::min(nearest, s.pc);
  }
  return (nearest - pc) / 4;
}

void Warp::next_lanes(bool ipdom, uint32_t& pc, uint32_t& mask) const {
  pc = 0;
  mask = 0;
  if (!m_live)
    return;
  if (ipdom) {
    for (auto t = m_stack.rbegin(); t != m_stack.rend(); ++t)
      if ((t->mask & m_live) && t->pc != PC_AT_RETURN) {
        pc = t->pc;
        mask = t->mask & m_live;
        return;
      }
    return;
  }
  uint64_t best = ~uint64_t{0};
  for (uint32_t m = m_live; m; m &= m - 1) {
    const cpu::HartState& s = m_lanes[lowest(m)];
    best = std::min(best, uint64_t{s.x[SP]} << 32 | s.pc);
  }
  for (uint32_t m = m_live; m; m &= m - 1) {
    const cpu::HartState& s = m_lanes[lowest(m)];
    if ((uint64_t{s.x[SP]} << 32 | s.pc) == best)
      mask |= 1u << lowest(m);
  }
  pc = static_cast<uint32_t>(best);
}

void Warp::set_lane_pcs(uint32_t mask, uint32_t pc) {
  for (uint32_t m = mask; m; m &= m - 1)
    m_lanes[lowest(m)].pc = pc;
}

namespace {

/// What the warp loop needs to know about an instruction beyond its semantics. OP_LOAD and
/// OP_STORE are the decoded word's own bits (cpu::Decoded::flags); OP_CONTROL and OP_CSR (reads
/// or writes CSR state that the warp caches: instret, fflags, frm, mstatus) come by operation.
enum : uint8_t {
  OP_LOAD = cpu::DECODED_LOAD,
  OP_STORE = cpu::DECODED_STORE,
  OP_CONTROL = 8,
  OP_CSR = 16
};

std::array<uint8_t, static_cast<size_t>(cpu::Op::COUNT)> make_op_flags() {
  std::array<uint8_t, static_cast<size_t>(cpu::Op::COUNT)> t{}; // one per row, ILLEGAL included
  for (size_t i = 0; i < t.size(); ++i) {
    switch (cpu::insn_info(static_cast<cpu::Op>(i)).timing) {
    case cpu::TimingClass::BRANCH:
    case cpu::TimingClass::JUMP:
    case cpu::TimingClass::SYSTEM:
      // The next pc may differ from pc + 4 (and between lanes); mret writes mstatus.
      t[i] = OP_CONTROL | (static_cast<cpu::Op>(i) == cpu::Op::MRET ? OP_CSR : 0);
      break;
    case cpu::TimingClass::CSR:
      t[i] = OP_CSR;
      break;
    default:
      break;
    }
  }
  return t;
}

// At namespace scope (the isa table it reads is constant-initialized): no guard per lookup.
const std::array<uint8_t, static_cast<size_t>(cpu::Op::COUNT)> OP_FLAGS = make_op_flags();

/// The OP_* flags of a fetched word `d`.
inline uint8_t op_flags(const cpu::Decoded& d) {
  return (d.flags & (OP_LOAD | OP_STORE)) | OP_FLAGS[static_cast<size_t>(d.op)];
}

/// The F state every live lane shares (what LaneLoop::host_fp needs to know).
Warp::FpSummary summarize(const cpu::HartState* lanes, uint32_t live) {
  Warp::FpSummary f{true, true, true, 0x1f, 0};
  for (uint32_t m = live; m; m &= m - 1) {
    const cpu::HartState& s = lanes[lowest(m)];
    f.common &= s.fflags;
    f.fs_dirty &= (s.mstatus & cpu::mstatus::FS) == cpu::mstatus::FS_DIRTY;
    f.on_rne &= s.frm == cpu::fp::RNE;
  }
  f.on_rne &= f.fs_dirty;
  f.host_common = cpu::fp::host_flag_bits(f.common);
  return f;
}

/// Runs a lane body of cpu::exec_each on every active lane in lane order; stops at the first
/// lane that traps. Next pcs go to npc[lane] unless the instruction is known to be sequential
/// (SEQUENTIAL: the next pc is pc + 4, npc is not written). Lane: the lanes' memory.
template <bool SEQUENTIAL, typename Lane = LaneMemory::Lane>
struct LaneLoop {
  const cpu::Decoded* d; // the instruction dispatched (set per instruction of a run)
  cpu::HartState* lanes;
  const Warp::LaneList& list; // the lanes of the instruction's mask
  uint32_t live;
  Warp::FpSummary& fp;
  LaneMemory& mem;
  uint32_t* npc;
  unsigned trap_lane = 0;

  /// An F operation rounded on the host FPU. When every live lane has FS Dirty and rounds RNE,
  /// the lanes run with one read of the host flags for the instruction: if no lane raised a
  /// flag outside the flags all live lanes hold, every lane's fflags are already exact; else
  /// the instruction runs again with per-lane flags, from the lanes' destinations as they were
  /// when it also reads them (when it does not, running it again rewrites them alike).
  template <typename Body>
  __attribute__((always_inline)) cpu::ExecResult host_fp(Body&& body) {
    if (!fp.valid)
      fp = summarize(lanes, live);
    if (!fp.on_rne || (d->rm != cpu::fp::DYN && d->rm != cpu::fp::RNE)) {
      // Per-lane flags; the lanes' FS may turn Dirty: look again at the next instruction.
      fp.valid = fp.on_rne;
      return (*this)([&](cpu::HartState & s, auto& lm)
                         __attribute__((always_inline)) { return body(s, lm, std::true_type{}); });
    }
    // The index compare may match registers of different files (x and f): then it only saves
    // what needs no saving.
    if (d->rd == d->rs1 || d->rd == d->rs2 || d->rd == d->rs3)
      return host_fp_group<true>(body);
    return host_fp_group<false>(body);
  }
  /// An F instruction that needs FS on (cpu::exec_each's GRUG_LANE_FS): when every live lane
  /// has FS Dirty, the lanes run without checking or setting it.
  template <typename Body>
  __attribute__((always_inline)) cpu::ExecResult fs_on(Body&& body) {
    if (!fp.valid)
      fp = summarize(lanes, live);
    if (fp.fs_dirty)
      return (*this)([&](cpu::HartState & s, auto& lm)
                         __attribute__((always_inline)) { return body(s, lm, std::true_type{}); });
    fp.valid = false; // the lanes' FS may turn Dirty: look again at the next instruction
    return (*this)([&](cpu::HartState & s, auto& lm)
                       __attribute__((always_inline)) { return body(s, lm, std::false_type{}); });
  }
  template <bool SAVE, typename Body>
  __attribute__((always_inline)) cpu::ExecResult host_fp_group(Body& body) {
    const uint32_t host_common = fp.host_common, rd = d->rd;
    uint32_t old[32];
    cpu::ExecResult r{};
    cpu::fp::flags_begin(host_common);
    const uint32_t n = list.n;
    for (uint32_t i = 0; i < n; ++i) {
      cpu::HartState& s = *list.state[i];
      Lane lm{mem, list.slot[i]};
      if constexpr (SAVE)
        old[i] = s.f[rd];
      r = body(s, lm, std::false_type{});
      if constexpr (!SEQUENTIAL)
        npc[list.lane[i]] = r.next_pc;
    }
    if (__builtin_expect(cpu::fp::host_raised_outside(host_common), 0)) {
      fp.valid = false; // flags grow: the next instruction sees the larger common set
      if constexpr (SAVE)
        for (uint32_t i = 0; i < n; ++i)
          list.state[i]->f[rd] = old[i];
      for (uint32_t i = 0; i < n; ++i) {
        Lane lm{mem, list.slot[i]};
        body(*list.state[i], lm, std::true_type{});
      }
    }
    return r;
  }

  template <typename Body>
  __attribute__((always_inline)) cpu::ExecResult operator()(Body&& body) {
    cpu::ExecResult r{};
    const uint32_t n = list.n;
    for (uint32_t i = 0; i < n; ++i) {
      Lane lm{mem, list.slot[i]};
      r = body(*list.state[i], lm);
      if (r.event == cpu::Event::TRAP) {
        trap_lane = list.lane[i];
        return r;
      }
      if constexpr (!SEQUENTIAL)
        npc[list.lane[i]] = r.next_pc;
    }
    return r;
  }
};

} // namespace

void Warp::fault(StepResult& r, uint32_t pc, unsigned lane, cpu::Exception cause, uint32_t tval,
                 std::string detail) {
  r.kind = StepResult::Kind::FAULT;
  r.lane = lane;
  r.cause = cause;
  r.tval = tval;
  m_fault_detail = std::move(detail);
  m_lanes[lane].pc = pc;
}

__attribute__((always_inline)) inline void Warp::step_into(const WarpEnv& env, uint64_t cycle,
                                                           StepResult& r) {
  uint32_t pc = 0, mask = 0;
  const cpu::Decoded* d = nullptr;
  const bool ipdom = env.policy == Reconvergence::IPDOM;
  if (!peek(env, pc, mask, d)) {
    m_live = 0;
    return;
  }
  m_selected = false; // executed now
  r.kind = StepResult::Kind::ISSUED;
  r.pc = pc;
  r.mask = mask;
  if (!d || (d->flags & cpu::DECODED_FETCH_FAULT)) {
    fault(r, pc, lowest(mask), cpu::Exception::INSN_ACCESS, pc,
          "instruction fetch outside the decoded code range");
    return;
  }
  r.op = d->op;
  r.insn = d;
  if (ipdom && masked_branch(*d, pc)) {
    retire(mask);
    take_branch(env, *d, pc, mask, r);
    return;
  }
  const uint8_t flags = op_flags(*d);
  uint32_t npc[32];
  if (mask != m_list.mask)
    make_lane_list(mask);
  LaneLoop<false> loop{d, m_lanes.data(), m_list, m_live, m_fp, env.mem, npc};
  if (!execute<false>(env, cycle, pc, mask, *d, flags, loop, r))
    return;

  // Threads that wrote the exit CSR leave the warp.
  const uint32_t exited = m_exit_pending & mask;
  m_exit_pending = 0;
  if (exited) {
    m_live &= ~exited;
    for (Entry& en : m_stack)
      en.mask &= ~exited;
    r.exited = exited;
  }
  const uint32_t go_on = mask & ~exited;
  if (!go_on)
    return;
  if (ipdom) {
    if (!(flags & OP_CONTROL))
      continue_at(env, pc + 4, next_in_page(*d, pc)); // uniform, not a branch
    else
      advance_ipdom(env, *d, pc, go_on, npc, r);
    return;
  }
  // MinSP-PC: every lane keeps its own pc.
  const uint32_t first = npc[lowest(go_on)];
  for (uint32_t m = go_on; m; m &= m - 1) {
    const unsigned l = lowest(m);
    m_lanes[l].pc = npc[l];
    r.diverged |= npc[l] != first;
  }
}

__attribute__((always_inline)) inline void Warp::continue_at(const WarpEnv& env, uint32_t pc,
                                                             const cpu::Decoded* at) {
  Entry& t = m_stack.back();
  t.pc = pc;
  if (runs_on(t))
    select(pc, t.mask, at ? at : env.dcache.lookup(pc));
}

template <bool SEQUENTIAL, typename Loop>
__attribute__((always_inline)) inline bool
Warp::execute(const WarpEnv& env, uint64_t cycle, uint32_t pc, uint32_t mask,
              const cpu::Decoded& insn, uint8_t flags, Loop& loop, StepResult& r) {
  const cpu::Decoded* d = &insn;
  // One dispatch of the decoded instruction, its lane body run on every active lane.
  if (flags & (OP_LOAD | OP_STORE))
    env.mem.begin_insn(flags & OP_STORE, cycle);
  if (!SEQUENTIAL && (flags & OP_CSR)) {
    flush_instret();
    m_fp.valid = false;
    m_env = &env; // what the identity CSRs read
    m_exec_mask = mask;
  }
  const cpu::ExecResult e = cpu::exec_each(*d, pc, loop);
  if (e.event == cpu::Event::TRAP) {
    const bool access =
        e.cause == cpu::Exception::LOAD_ACCESS || e.cause == cpu::Exception::STORE_ACCESS;
    r.bus_error = access && env.mem.bus_error();
    fault(r, pc, loop.trap_lane, e.cause, e.tval, access ? env.mem.error() : std::string());
    return false;
  }
  if (flags & (OP_LOAD | OP_STORE)) {
    r.transactions = env.mem.end_insn();
    if constexpr (!SEQUENTIAL) // (run() has no use for it)
      r.mem_done = env.mem.bus() ? env.mem.done_cycle() : 0;
    if (env.mem.store_failed()) {
      const unsigned lane = env.mem.failed_slot() - m_first_slot;
      r.bus_error = env.mem.bus_error();
      const cpu::HartState& s = m_lanes[lane];
      fault(r, pc, lane, cpu::Exception::STORE_ACCESS, s.x[d->rs1] + uint32_t(d->imm),
            env.mem.error());
      return false;
    }
  }
  if (!SEQUENTIAL && e.event == cpu::Event::ACCEL) {
    std::string error = "no accelerator attached to the core";
    AccelRequest req{d,      pc,     mask,         m_lanes.data(), m_warp_size,
                     m_core, m_warp, m_first_slot, cycle,          0};
    if (!env.accel || !env.accel->execute(req, error)) {
      fault(r, pc, lowest(mask), cpu::Exception::ILLEGAL_INSN, d->raw, error);
      return false;
    }
    r.accel_cycles = req.result_cycles;
  }
  if constexpr (!SEQUENTIAL)
    retire(mask); // a sequential run retires its instructions at its end
  return true;
}

void Warp::step_out_of_line(const WarpEnv& env, StepResult& r) {
  step_into(env, 0, r);
}

void Warp::step(const WarpEnv& env, uint64_t cycle, StepResult& r) {
  // What step_into() may leave unset (the rest it sets for an ISSUED or FAULT step).
  r.kind = StepResult::Kind::DONE;
  r.transactions = 0;
  r.diverged = false;
  r.exited = 0;
  r.accel_cycles = 0;
  r.mem_done = 0;
  r.bus_error = false;
  step_into(env, cycle, r);
}

uint32_t Warp::run_translated(const WarpEnv& env, uint32_t pc, uint32_t words, uint32_t len,
                              const cpu::Decoded* d, uint64_t& transactions, StepResult& r) {
  RunTranslator& tr = *env.translator;
  RunTranslator::Run& t = tr.find(pc, words, d);
  if (!t.count || t.count > len)
    return 0;
  if (t.uses_fp) {
    // As LaneLoop::host_fp's group path: every live lane with FS Dirty and rounding RNE.
    if (!m_fp.valid)
      m_fp = summarize(m_lanes.data(), m_live);
    if (!m_fp.on_rne)
      return 0;
  }
  const uint32_t n = m_list.n;
  uint32_t* const save = tr.save_table();
  uint32_t* const segs = tr.segment_table();
  RunLanes lanes{m_list.state,           m_list.slot,      save, segs,
                 env.mem.layout().pages, tr.store_table(), n,    0};
  if (t.host_fp)
    cpu::fp::flags_begin(m_fp.host_common);
  uint32_t gave_up = t.code(&lanes);
  const bool flags = !gave_up && t.host_fp && cpu::fp::host_raised_outside(m_fp.host_common);
  if (gave_up || flags) {
    // The lanes that ran (all of them when a flag was raised) get back what the run wrote;
    // the interpreter runs it, with per-lane flags or up to the fault.
    const uint32_t ran = flags ? n : gave_up;
    for (uint32_t i = 0; i < ran; ++i) {
      auto* s = reinterpret_cast<unsigned char*>(m_list.state[i]);
      for (uint32_t j = 0; j < t.saved; ++j)
        std::memcpy(s + t.save_off[j], &save[i * t.saved + j], 4);
    }
    if (!flags && ++t.bails == RunTranslator::MAX_BAILS)
      t.count = 0; // it gives up too often (a page without DMI): interpret it
    return 0;
  }
  unsigned last = 0;
  for (uint32_t j = 0; j < t.loads; ++j) {
    last = env.mem.replay_load(segs + j * RunTranslator::MAX_LANES, n);
    transactions += last;
  }
  if (t.last_load)
    r.transactions = last;
  if (t.store_size) {
    // Every lane staged the run's store: written now, after every lane's loads; else the
    // interpreter runs it.
    if (lanes.store_refused)
      return t.count - 1;
    r.transactions = env.mem.replay_store(lanes.store, n, t.store_size);
    transactions += r.transactions;
  }
  return t.count;
}

StepResult Warp::run(const WarpEnv& env, uint32_t n, RunTally& t) {
  if (env.mem.bus()) // its sequential runs take the direct path (LaneMemory::DirectLane)
    throw std::logic_error("simt::Warp::run: functional mode only (the memory is on its bus path)");
  return env.policy == Reconvergence::IPDOM ? run_policy<true>(env, n, t)
                                            : run_policy<false>(env, n, t);
}

/// What run_policy() counts, in locals (host registers) added to the tally once at its end.
/// The function profile counts a run of words of one function [lo, hi) and is looked up only
/// when the pc leaves it.
struct Warp::RunCounts {
  RunTally& t;
  uint64_t issued = 0, lanes = 0, transactions = 0, divergences = 0, fn_warp = 0, fn_lane = 0;
  uint32_t lo = 0, hi = 0, fi;
  uint32_t last_mask = 0, active = 0; // the mask changes rarely: count its lanes once
  const uint32_t base;                // t.prof_base

  explicit RunCounts(RunTally& tally) : t(tally), fi(tally.nfunc), base(tally.prof_base) {}
  /// Enters the profile run [lo, hi) holding `pc` (when pc is outside the current one).
  __attribute__((always_inline)) void enter(uint32_t pc) {
    const uint32_t off = (pc - base) / 4;
    if (off - lo >= hi - lo) {
      t.fn_warp[fi] += fn_warp;
      t.fn_lane[fi] += fn_lane;
      fn_warp = fn_lane = 0;
      const int32_t f = off < t.prof_words ? t.prof_func[off] : -1;
      fi = f < 0 ? t.nfunc : static_cast<uint32_t>(f);
      lo = off < t.prof_words ? t.prof_run[off].first : off;
      hi = off < t.prof_words ? t.prof_run[off].second : off + 1;
    }
  }
  /// The words from `pc` to the end of the profile run entered last.
  uint32_t words_left(uint32_t pc) const { return hi - (pc - base) / 4; }
  /// Counts `c` instructions of `mask` in the profile run entered last.
  __attribute__((always_inline)) void add(uint32_t mask, uint32_t c) {
    if (mask != last_mask) {
      last_mask = mask;
      active = lanes_in(mask);
    }
    issued += c;
    lanes += uint64_t{active} * c;
    fn_warp += c;
    fn_lane += uint64_t{active} * c;
  }
  void flush() {
    t.fn_warp[fi] += fn_warp;
    t.fn_lane[fi] += fn_lane;
    t.issued += issued;
    t.lanes += lanes;
    t.transactions += transactions;
    t.divergences += divergences;
  }
};

inline bool Warp::selected_run(const WarpEnv& env, uint32_t& run) {
  // IPDOM: after a divergence or a reconvergence nothing is selected yet; MinSP-PC: nothing is
  // ever. Select now, so that a sequential instruction there starts a run.
  uint32_t pc = 0, mask = 0;
  const cpu::Decoded* d = nullptr;
  if (!(m_selected || peek(env, pc, mask, d)) || !m_selected_d)
    return false;
  run = m_selected_d->run; // (DecodeCache::sequential_run())
  return run || masked_branch(*m_selected_d, m_selected_pc);
}

template <bool IPDOM>
inline uint32_t Warp::interpret_run(const WarpEnv& env, uint32_t words, uint32_t len, uint32_t mask,
                                    uint32_t& pc, const cpu::Decoded*& d, uint8_t& flags,
                                    uint64_t& transactions, StepResult& r) {
  // The lane list and the lane loop are the run's (one mask); the loop's instruction is set per
  // instruction.
  if (mask != m_list.mask)
    make_lane_list(mask);
  LaneLoop<true, LaneMemory::DirectLane> loop{d,    m_lanes.data(), m_list, m_live,
                                              m_fp, env.mem,        nullptr};
  // The run's translated prefix first, lane after lane (MinSP-PC: its translator ends them
  // after a write of sp too); the interpreter goes on from the first word it left.
  uint32_t done = 0;
  bool ended = false; // the translation ran the whole run (to its end, store or sp write)
  if (env.translator && len >= RunTranslator::MIN_LENGTH) {
    done = run_translated(env, pc, words, len, d, transactions, r);
    ended = done == len ||
            (done && ((d[done - 1].flags & OP_STORE) || (!IPDOM && d[done - 1].rd == SP)));
    const uint32_t at = ended ? done - 1 : done; // the last word run, or the next one
    pc += 4 * at;
    d += at;
  }
  flags = d->flags; // (in a run: only its OP_LOAD and OP_STORE bits)
  // NOLINTNEXTLINE(bugprone-infinite-loop): `ended` only guards entry; break leaves.
  for (; !ended;) {
    loop.d = d;
    if (!execute<true>(env, 0, pc, mask, *d, flags, loop, r))
      break;
    if (flags & (OP_LOAD | OP_STORE))
      transactions += r.transactions; // (set by memory instructions only)
    // (MinSP-PC: any word whose rd field is 2 ends the run, an f2 destination too, which only
    // ends it early.)
    if (++done == len || (flags & OP_STORE) || (!IPDOM && d->rd == SP))
      break;
    pc += 4;
    ++d;
    flags = d->flags;
  }
  return done;
}

template <bool IPDOM>
inline uint32_t Warp::end_run(const WarpEnv& env, uint32_t run, bool stopped, uint32_t mask,
                              uint8_t flags, uint32_t& pc, const cpu::Decoded*& d,
                              uint64_t& divergences, StepResult& r) {
  // The conditional branch that ends the run (read after the run's store, if any), when the
  // bounds leave room for it.
  const cpu::Decoded* b = nullptr;
  if (!stopped) {
    b = run ? next_in_page(*d, pc) : d;
    if (b && !masked_branch(*b, run ? pc + 4 : pc))
      b = nullptr;
  }
  if (b) {
    pc = run ? pc + 4 : pc;
    d = b;
    r.transactions = 0;
    if constexpr (IPDOM)
      divergences += take_branch(env, *b, pc, mask, r);
    else
      divergences += take_branch_minsp_pc(*b, pc, mask, r);
    return 1;
  }
  if constexpr (IPDOM)
    continue_at(env, pc + 4, next_in_page(*d, pc)); // uniform, not a branch
  else
    set_lane_pcs(mask, pc + 4);
  if (!(flags & (OP_LOAD | OP_STORE)))
    r.transactions = 0; // the last instruction's
  return 0;
}

template <bool IPDOM>
inline uint32_t Warp::run_sequential(const WarpEnv& env, uint32_t room, uint32_t run, RunCounts& c,
                                     StepResult& r) {
  // A sequential run of the selected lanes (no branch, no CSR access, so no exit and no
  // divergence) runs back to back, exactly as step_into() would run it, without the selection
  // and the bookkeeping per instruction. Its length is bounded once by the decode cache's
  // sequential run, the slice and the function-profile run, and by the policy: IPDOM, the top
  // entry's reconvergence point (then the conditional branch after the run runs too);
  // MinSP-PC, the pc of the nearest other lanes with the same sp (there the selection would
  // take them in). It ends after a store (which may rewrite the code after it) and, MinSP-PC,
  // after a write of sp (which changes the lanes' priority).
  const uint32_t mask = m_selected_mask;
  uint32_t pc = m_selected_pc;
  const cpu::Decoded* d = m_selected_d;
  m_selected = false;
  uint32_t bound; // the policy's and the profile run's bound (what a translation covers)
  if constexpr (IPDOM) {
    const Entry& top = m_stack.back();
    bound = top.depth != top.rpc_depth ? ~0u : top.rpc == RPC_RETURN ? 1 : (top.rpc - pc) / 4;
  } else {
    bound = minsp_pc_run_bound(pc, mask);
  }
  c.enter(pc);
  bound = std::min(bound, c.words_left(pc));
  const uint32_t limit = std::min(room, bound); // and the slice's
  const uint32_t len = std::min(run, limit);
  uint32_t done = 0;
  uint8_t flags = 0;
  if (len) {
    done =
        interpret_run<IPDOM>(env, std::min(run, bound), len, mask, pc, d, flags, c.transactions, r);
    if (r.kind == StepResult::Kind::FAULT) {
      c.add(mask, done);
      retire(mask, done);
      r.pc = pc; // the instruction that faulted
      r.mask = mask;
      r.op = d->op;
      r.insn = d;
      if constexpr (IPDOM)
        m_stack.back().pc = pc;
      else
        set_lane_pcs(mask, pc);
      return done;
    }
  }
  done +=
      end_run<IPDOM>(env, run, done < run || done == limit, mask, flags, pc, d, c.divergences, r);
  c.add(mask, done);
  retire(mask, done);
  r.kind = StepResult::Kind::ISSUED;
  r.pc = pc; // the last instruction
  r.mask = mask;
  r.op = d->op;
  r.insn = d;
  return done;
}

template <bool IPDOM>
StepResult Warp::run_policy(const WarpEnv& env, uint32_t n, RunTally& t) {
  StepResult r;
  RunCounts c(t);
  for (uint32_t k = 0; k < n;) {
    // What step_into() may leave unset (the rest it sets for an ISSUED instruction).
    r.kind = StepResult::Kind::DONE;
    r.transactions = 0;
    r.diverged = false;
    r.exited = 0;
    uint32_t run = 0;
    if (selected_run(env, run)) {
      const uint32_t done = run_sequential<IPDOM>(env, n - k, run, c, r);
      if (r.kind == StepResult::Kind::FAULT)
        break;
      k += done;
      continue;
    }
    if constexpr (IPDOM)
      step_out_of_line(env, r);
    else
      step_into(env, 0, r); // MinSP-PC: every instruction outside a run
    if (r.kind != StepResult::Kind::ISSUED)
      break;
    c.enter(r.pc);
    c.add(r.mask, 1);
    c.transactions += r.transactions;
    c.divergences += r.diverged;
    ++k;
    if (r.exited || m_live == 0)
      break;
  }
  c.flush();
  return r;
}

bool Warp::masked_branch(const cpu::Decoded& d, uint32_t pc) {
  // (A taken branch to a misaligned target traps: step_into() reports it.)
  return cpu::with_branch_op(d.op, [](auto) {}) && !((pc + static_cast<uint32_t>(d.imm)) & 2);
}

inline uint32_t Warp::taken_lanes(const cpu::Decoded& d, uint32_t mask) {
  if (mask != m_list.mask)
    make_lane_list(mask);
  const uint32_t n = m_list.n, rs1 = d.rs1, rs2 = d.rs2;
  uint32_t taken = 0;
  cpu::with_branch_op(
      d.op, [&](auto op) __attribute__((always_inline)) {
        for (uint32_t i = 0; i < n; ++i) {
          const cpu::HartState& s = *m_list.state[i];
          taken |= uint32_t{cpu::branch_taken<decltype(op)::value>(s.x[rs1], s.x[rs2])}
                   << m_list.lane[i];
        }
      });
  return taken;
}

inline bool Warp::take_branch_minsp_pc(const cpu::Decoded& d, uint32_t pc, uint32_t mask,
                                       StepResult& r) {
  const uint32_t taken = taken_lanes(d, mask);
  const uint32_t target = pc + static_cast<uint32_t>(d.imm), next = pc + 4;
  set_lane_pcs(taken, target);
  set_lane_pcs(mask & ~taken, next);
  r.diverged = taken != 0 && taken != mask && target != next;
  return r.diverged;
}

inline bool Warp::take_branch(const WarpEnv& env, const cpu::Decoded& d, uint32_t pc, uint32_t mask,
                              StepResult& r) {
  const uint32_t taken = taken_lanes(d, mask);
  const uint32_t target = pc + static_cast<uint32_t>(d.imm), next = pc + 4;
  if (taken == 0 || taken == mask || target == next) {
    continue_at(env, taken ? target : next, taken ? nullptr : next_in_page(d, pc)); // uniform
    return false;
  }
  // Divergence: two targets, the lanes of `taken` and the others.
  r.diverged = true;
  const uint32_t not_taken = mask & ~taken;
  const bool back = target < next;
  const uint32_t targets[2] = {back ? target : next, back ? next : target};
  const uint32_t groups[2] = {back ? taken : not_taken, back ? not_taken : taken};
  const int32_t depth = m_stack.back().depth;
  diverge(env.table.reconvergence_pc(pc), depth, depth, targets, groups, 2);
  return true;
}

void Warp::advance_ipdom(const WarpEnv& env, const cpu::Decoded& d, uint32_t pc, uint32_t mask,
                         const uint32_t* npc, StepResult& r) {
  const bool jump = d.op == cpu::Op::JAL || d.op == cpu::Op::JALR;
  const bool call = jump && d.rd == RA;
  const bool ret = is_return(d);
  Entry& t = m_stack.back();
  const int32_t pre = t.depth;
  const int32_t post = pre + (call ? 1 : 0) - (ret ? 1 : 0);
  const uint32_t first = npc[lowest(mask)];
  bool uniform = true;
  for (uint32_t m = mask; m; m &= m - 1)
    uniform &= npc[lowest(m)] == first;
  if (uniform) {
    t.depth = post;
    continue_at(env, first, nullptr);
    return;
  }

  // Divergence: one entry per distinct target.
  r.diverged = true;
  uint32_t targets[32], groups[32];
  unsigned n = 0;
  for (uint32_t m = mask; m; m &= m - 1)
    targets[n++] = npc[lowest(m)];
  std::sort(targets, targets + n);
  n = static_cast<unsigned>(std::unique(targets, targets + n) - targets);
  for (unsigned k = 0; k < n; ++k) {
    groups[k] = 0;
    for (uint32_t m = mask; m; m &= m - 1)
      if (npc[lowest(m)] == targets[k])
        groups[k] |= 1u << lowest(m);
  }
  diverge(call ? pc + 4 : env.table.reconvergence_pc(pc), pre, post, targets, groups, n);
}

void Warp::diverge(uint32_t rpc, int32_t pre, int32_t post, const uint32_t* targets,
                   const uint32_t* groups, unsigned n) {
  Entry& t = m_stack.back();
  t.pc = rpc == RPC_RETURN ? PC_AT_RETURN : rpc;
  t.depth = pre;
  for (unsigned k = n; k-- > 0;) {
    if (targets[k] == rpc && post == pre)
      continue; // already at the reconvergence point: wait in the entry below
    m_stack.push_back({targets[k], rpc, groups[k], pre, post});
  }
}

} // namespace simt
