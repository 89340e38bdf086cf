#pragma once
/// One warp: warp_size lanes, each with its own architectural state (cpu::HartState), that
/// execute one decoded instruction together under an active mask. Divergence is handled by
/// the policy of the launch: a reconvergence stack (IPDOM) or per-lane pcs (MinSP-PC). The
/// identity CSRs and the thread-exit CSR are this warp's cpu::CsrExtension. No timing here.

#include "models/cpu/decode_cache.h"
#include "models/cpu/hart_state.h"
#include "models/simt/accel_port.h"
#include "models/simt/lane_memory.h"
#include "models/simt/reconvergence_table.h"
#include "models/simt/run_translator.h"
#include "models/simt/simt_params.h"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace simt {

/// Lanes in `mask` (portable: the default x86-64 target has no popcnt instruction, and the
/// builtin would be a library call per warp instruction).
inline uint32_t lanes_in(uint32_t mask) {
  mask = mask - ((mask >> 1) & 0x55555555u);
  mask = (mask & 0x33333333u) + ((mask >> 2) & 0x33333333u);
  return (((mask + (mask >> 4)) & 0x0f0f0f0fu) * 0x01010101u) >> 24;
}

/// What a warp instruction needs from its core and cluster.
struct WarpEnv {
  cpu::DecodeCache& dcache;
  LaneMemory& mem;
  RunTranslator* translator; ///< functional mode: translated sequential runs; nullptr: none
  const ReconvergenceTable& table;
  AccelPort* accel;
  Reconvergence policy;
  uint32_t thread_count;
  uint32_t cores;
  uint32_t warps_per_core;
};

/// The outcome of one step().
struct StepResult {
  enum class Kind : uint8_t { ISSUED, DONE, FAULT };
  Kind kind = Kind::DONE;
  uint32_t pc = 0;
  uint32_t mask = 0;         ///< lanes that executed the instruction
  unsigned transactions = 0; ///< coalesced memory transactions
  bool diverged = false;     ///< the lanes left with different next pcs
  uint32_t exited = 0;       ///< lanes whose thread exited with this instruction
  uint64_t accel_cycles = 0; ///< the accelerator's result latency (custom-0), 0: the table's
  uint64_t mem_done = 0;     ///< bus path: kernel cycle the last memory transaction completed
  const cpu::Decoded* insn = nullptr; ///< the instruction (ISSUED), for the timing model
  cpu::Op op = cpu::Op::ILLEGAL;      ///< the instruction (its timing class for a timing model)
  // Valid for FAULT:
  uint32_t lane = 0;
  cpu::Exception cause = cpu::Exception::ILLEGAL_INSN;
  uint32_t tval = 0;
  bool bus_error = false; ///< an access fault the bus answered with an error
};

/// Functional mode: what Warp::run() adds up over the instructions it issues, and the
/// per-function profile it counts them in (code word (pc - prof_base) / 4 belongs to function
/// prof_func[word], -1 or beyond prof_words: none, counted at index nfunc; prof_run[word] is
/// the run of words [first, second) around it that map to the same index).
struct RunTally {
  uint64_t issued = 0;
  uint64_t lanes = 0;
  uint64_t transactions = 0;
  uint64_t divergences = 0;
  const int32_t* prof_func = nullptr;
  const std::pair<uint32_t, uint32_t>* prof_run = nullptr;
  uint32_t prof_words = 0;
  uint32_t prof_base = 0;
  uint32_t nfunc = 0;
  uint64_t* fn_warp = nullptr;
  uint64_t* fn_lane = nullptr;
};

class Warp final : public cpu::CsrExtension {
public:
  /// A reconvergence-stack entry: lanes `mask` run at `pc` (call depth `depth`) until they
  /// reach `rpc` at depth `rpc_depth`.
  struct Entry {
    uint32_t pc;
    uint32_t rpc;
    uint32_t mask;
    int32_t rpc_depth;
    int32_t depth;
  };
  /// The F state all live lanes share, cached between instructions (host-FPU fast path):
  /// `common` is a subset of every live lane's fflags (they only grow between CSR accesses),
  /// `host_common` the same flags as host status bits (cpu::fp::host_flag_bits()), `on_rne`:
  /// every live lane has FS Dirty and frm = RNE, `fs_dirty`: every live lane has FS Dirty. Not
  /// `valid` after a CSR access.
  struct FpSummary {
    bool valid;
    bool on_rne;
    bool fs_dirty;
    uint32_t common;
    uint32_t host_common;
  };
  /// The lanes of `mask` in lane order and their state, for the lane loops (rebuilt when an
  /// instruction's mask differs).
  struct LaneList {
    uint32_t mask = 0;
    uint32_t n = 0;
    uint8_t lane[32] = {};
    uint32_t slot[32] = {}; ///< thread slot of lane[i] (the warp's first slot + lane)
    cpu::HartState* state[32] = {};
  };
  /// rpc of the bottom entry: never reached.
  static constexpr uint32_t RPC_NONE = 0xfffffffeu;
  /// pc of an entry whose lanes reconverge at a function return not yet known.
  static constexpr uint32_t PC_AT_RETURN = 0xfffffffdu;

  Warp(uint32_t core, uint32_t warp, uint32_t warp_size, uint32_t first_slot);
  Warp(const Warp&) = delete;
  Warp& operator=(const Warp&) = delete;

  /// Starts threads first_thread + lane for the lanes of `mask` at `entry` with a0 = arg and
  /// sp = stack_top; the other lanes stay idle.
  void launch(uint32_t entry, uint32_t arg, uint32_t stack_top, uint32_t first_thread,
              uint32_t mask);
  /// The warp instruction the policy selects next (its pc, lanes and decoded instruction,
  /// nullptr outside the decoded range) without executing it; false when no lane is live.
  /// The selection is kept for the next step() (lanes() must not change in between).
  bool peek(const WarpEnv& env, uint32_t& pc, uint32_t& mask, const cpu::Decoded*& d) {
    if (m_selected) {
      pc = m_selected_pc;
      mask = m_selected_mask;
      d = m_selected_d;
      return true;
    }
    if (!(env.policy == Reconvergence::IPDOM ? select_ipdom(env, pc, mask, d)
                                             : select_minsp_pc(env, pc, mask, d)))
      return false;
    select(pc, mask, d);
    return true;
  }
  /// Drops a kept selection (its decoded instruction), e.g. when the decode cache is cleared.
  void forget_selection() { m_selected = false; }
  /// Executes one warp instruction for the lanes the policy selects; `cycle` is its issue
  /// cycle (timed mode: the memory transactions and accelerator requests happen then). `r`
  /// (the caller's, kept between steps) becomes its result.
  void step(const WarpEnv& env, uint64_t cycle, StepResult& r);
  /// Functional mode: up to `n` step()s in one call, the issued ones counted in `tally`; stops
  /// after an instruction that faulted (not counted), let threads exit, or found no live
  /// lane. Returns the last step's result. The memory must be on its direct path
  /// (!env.mem.bus(); std::logic_error otherwise).
  StepResult run(const WarpEnv& env, uint32_t n, RunTally& tally);
  bool done() const { return m_live == 0; }
  void stop() {
    m_live = 0;
    m_stack.clear();
    m_selected = false;
  }

  uint32_t live_mask() const { return m_live; }
  uint32_t core() const { return m_core; }
  uint32_t index() const { return m_warp; }
  uint32_t first_thread() const { return m_first_thread; }
  uint32_t first_slot() const { return m_first_slot; }
  /// The lanes' architectural state (instret brought up to date).
  std::vector<cpu::HartState>& lanes() {
    flush_instret();
    return m_lanes;
  }
  const std::vector<Entry>& stack() const { return m_stack; }
  /// For a debugger: the lanes that run next and their pc (IPDOM: the top stack entry with a
  /// live lane; MinSP-PC: the live lanes of the least sp, then pc); mask 0 when none is live.
  void next_lanes(bool ipdom, uint32_t& pc, uint32_t& mask) const;
  /// Context of the last FAULT step (bus error text, ...), possibly empty.
  const std::string& fault_detail() const { return m_fault_detail; }

  bool read_csr(const cpu::HartState& s, uint32_t csr, uint32_t& value) override;
  bool write_csr(cpu::HartState& s, uint32_t csr, uint32_t value) override;

private:
  void step_into(const WarpEnv& env, uint64_t cycle, StepResult& r);
  /// Keeps `pc`, `mask`, `d` as the next warp instruction (peek() returns it).
  void select(uint32_t pc, uint32_t mask, const cpu::Decoded* d) {
    m_selected = true;
    m_selected_pc = pc;
    m_selected_mask = mask;
    m_selected_d = d;
  }
  /// IPDOM: whether entry `t` runs on at its pc, neither reconverging there in its frame nor
  /// waiting there for a return (else selecting it pops it).
  static bool runs_on(const Entry& t) {
    return t.depth != t.rpc_depth || (t.pc != t.rpc && t.rpc != RPC_RETURN);
  }
  /// run() under one policy (a function each, so that each loop has the host registers).
  template <bool IPDOM>
  __attribute__((noinline)) StepResult run_policy(const WarpEnv& env, uint32_t n, RunTally& t);
  struct RunCounts; // run_policy()'s counts (warp.cpp)
  /// Selects the next warp instruction; true when it starts a sequential run (`run`: the decode
  /// cache's length) or is a masked_branch() alone (`run` 0).
  __attribute__((always_inline)) bool selected_run(const WarpEnv& env, uint32_t& run);
  /// run_policy()'s sequential run from the selected instruction, with at most `room`
  /// instructions: how many ran; `r` is the last one's ISSUED step, or the FAULT.
  template <bool IPDOM>
  __attribute__((always_inline)) uint32_t run_sequential(const WarpEnv& env, uint32_t room,
                                                         uint32_t run, RunCounts& c, StepResult& r);
  /// The run's first `len` instructions (of `words` the bounds allow a translation) on the
  /// lanes of `mask` from `pc` (`d`): translated, then interpreted. Returns how many ran; `pc`,
  /// `d` and `flags` are then the last one's (after a FAULT in `r`: the one that faulted).
  template <bool IPDOM>
  __attribute__((always_inline)) uint32_t
  interpret_run(const WarpEnv& env, uint32_t words, uint32_t len, uint32_t mask, uint32_t& pc,
                const cpu::Decoded*& d, uint8_t& flags, uint64_t& transactions, StepResult& r);
  /// After a run ending at `pc` (`d`, `flags`; `run` 0: none, `d` is a branch): the
  /// conditional branch after it, unless the run `stopped` short of its end or at its bound,
  /// else the lanes go on at pc + 4. Returns the instructions it ran (0 or 1).
  template <bool IPDOM>
  __attribute__((always_inline)) uint32_t
  end_run(const WarpEnv& env, uint32_t run, bool stopped, uint32_t mask, uint8_t flags,
          uint32_t& pc, const cpu::Decoded*& d, uint64_t& divergences, StepResult& r);
  /// step_into() at cycle 0 for run(), out of its sequential-run loop (which then keeps the
  /// host registers to itself).
  __attribute__((noinline)) void step_out_of_line(const WarpEnv& env, StepResult& r);
  /// The translated prefix of the run of `words` words at `pc` (`d`), run on the lanes of
  /// m_list when it has at most `len` instructions (the slice's bound): how many instructions
  /// it ran (0: none, the lanes are as they were); their transactions are added to
  /// `transactions`, and r.transactions is the last one's.
  uint32_t run_translated(const WarpEnv& env, uint32_t pc, uint32_t words, uint32_t len,
                          const cpu::Decoded* d, uint64_t& transactions, StepResult& r);
  /// Executes `d` at `pc` on the lanes of `mask` (memory, accelerator, instret): the part of
  /// a step between selection and reconvergence. false after a fault (`r` is the FAULT).
  /// `loop` is the lane loop (warp.cpp) for `d` on the lanes of `mask` (the lane list's).
  /// SEQUENTIAL: `d` is in a cpu::DecodeCache::sequential_run() (no next pcs).
  template <bool SEQUENTIAL, typename Loop>
  __attribute__((always_inline)) bool execute(const WarpEnv& env, uint64_t cycle, uint32_t pc,
                                              uint32_t mask, const cpu::Decoded& d, uint8_t flags,
                                              Loop& loop, StepResult& r);
  /// IPDOM, after a uniform instruction: the top entry continues at `pc`, selected now unless
  /// it reconverges there (or waits there for a return); `at` is pc's decoded entry when the
  /// caller has it (nullptr: the decode cache's).
  void continue_at(const WarpEnv& env, uint32_t pc, const cpu::Decoded* at);
  /// The decoded entry of the word after `d` (at `pc`) when it is in the same decoded page,
  /// else nullptr.
  static const cpu::Decoded* next_in_page(const cpu::Decoded& d, uint32_t pc) {
    return ((pc + 4) & (cpu::DecodeCache::PAGE_SIZE - 1)) ? &d + 1 : nullptr;
  }
  /// Whether `d` at `pc` runs as a lane mask (take_branch(), take_branch_minsp_pc()): a
  /// conditional branch whose target is aligned (run() also runs one after a sequential run).
  static bool masked_branch(const cpu::Decoded& d, uint32_t pc);
  /// IPDOM: executes such a branch on the lanes of `mask` (the top entry's): the entry
  /// continues at the target or pc + 4 when the lanes agree, else they diverge. Returns whether
  /// they diverged (`r.diverged`).
  __attribute__((always_inline)) bool take_branch(const WarpEnv& env, const cpu::Decoded& d,
                                                  uint32_t pc, uint32_t mask, StepResult& r);
  /// The lanes of `mask` that take conditional branch `d`.
  __attribute__((always_inline)) uint32_t taken_lanes(const cpu::Decoded& d, uint32_t mask);
  /// MinSP-PC: executes such a branch on the lanes of `mask`: each goes on at the target or at
  /// pc + 4. Returns whether they diverged (`r.diverged`).
  __attribute__((always_inline)) bool take_branch_minsp_pc(const cpu::Decoded& d, uint32_t pc,
                                                           uint32_t mask, StepResult& r);
  bool select_ipdom(const WarpEnv& env, uint32_t& pc, uint32_t& mask, const cpu::Decoded*& d);
  bool select_minsp_pc(const WarpEnv& env, uint32_t& pc, uint32_t& mask, const cpu::Decoded*& d);
  /// MinSP-PC: how many instructions the lanes of `mask` (selected at `pc`) run before they
  /// reach the nearest pc of other live lanes with their sp (where the selection would take
  /// those in; with none, up to the end of the address space); their sp must not change
  /// meanwhile.
  uint32_t minsp_pc_run_bound(uint32_t pc, uint32_t mask) const;
  /// MinSP-PC: the lanes of `mask` go on at `pc`.
  void set_lane_pcs(uint32_t mask, uint32_t pc);
  void advance_ipdom(const WarpEnv& env, const cpu::Decoded& d, uint32_t pc, uint32_t mask,
                     const uint32_t* npc, StepResult& r);
  /// IPDOM divergence of the top entry (call depth `pre` before the instruction, `post` after
  /// it): it waits at its reconvergence point `rpc`; above it one entry per distinct target,
  /// `targets` ascending with lanes `groups`, the lowest target on top (a target at `rpc` in
  /// the same frame waits in the entry below instead).
  void diverge(uint32_t rpc, int32_t pre, int32_t post, const uint32_t* targets,
               const uint32_t* groups, unsigned n);
  /// instret is counted lazily: the last m_ret_n instructions retired on the lanes of
  /// m_ret_mask and are not yet in their HartState::instret. retire() adds `n` of `mask`.
  void retire(uint32_t mask, uint32_t n = 1) {
    if (mask != m_ret_mask) {
      flush_instret();
      m_ret_mask = mask;
    }
    m_ret_n += n;
  }
  void flush_instret();
  void make_lane_list(uint32_t mask);
  /// Turns `r` into the FAULT of `lane` at `pc`.
  void fault(StepResult& r, uint32_t pc, unsigned lane, cpu::Exception cause, uint32_t tval,
             std::string detail);

  uint32_t m_core;
  uint32_t m_warp;
  uint32_t m_warp_size;
  uint32_t m_first_slot;
  uint32_t m_first_thread = 0;
  uint32_t m_live = 0;         // lanes whose thread has not exited
  uint32_t m_exec_mask = 0;    // lanes of the instruction executing now
  uint32_t m_exit_pending = 0; // lanes that wrote the exit CSR in this instruction
  bool m_selected = false;     // peek() chose the next instruction: m_selected_pc/mask
  uint32_t m_selected_pc = 0;
  uint32_t m_selected_mask = 0;
  const cpu::Decoded* m_selected_d = nullptr;
  uint32_t m_ret_mask = 0;
  uint64_t m_ret_n = 0;
  FpSummary m_fp{false, false, false, 0, 0};
  LaneList m_list;
  const WarpEnv* m_env = nullptr;
  std::vector<cpu::HartState> m_lanes;
  std::vector<Entry> m_stack;
  std::string m_fault_detail;
};

} // namespace simt
