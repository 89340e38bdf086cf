#pragma once
/// The SIMT cluster: `cores` SimtCores of resident warps, one shared predecode
/// cache, the lanes' memory path and the reconvergence table of the loaded kernel image.
/// A launch deals threads to warps (warp g of the launch to core g % cores), refills a warp
/// whose threads all exited with the next undealt group, and ends when every thread exited
/// or one lane faulted. SIMT efficiency is counted per kernel, per function and per kernel
/// entry symbol. Functional mode runs each core's warps in slices; timed mode (params.timed,
/// simt_cluster_timed.cpp) runs every core in cycle order (its warp that can issue first)
/// through a CoreTiming.

#include "models/cpu/decode_cache.h"
#include "models/cpu/elf_image.h"
#include "models/cpu/fault_report.h"
#include "models/simt/accel_port.h"
#include "models/simt/core_timing.h"
#include "models/simt/global_memory.h"
#include "models/simt/lane_memory.h"
#include "models/simt/reconvergence_table.h"
#include "models/simt/simt_core.h"
#include "models/simt/simt_params.h"
#include "tlm/output_file.h"
#include "tlm/stats.h"
#include "tlm/trace.h"

#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace simt {

class SimtCluster {
public:
  enum class State : uint8_t { IDLE, RUNNING, DONE, FAULT };
  /// The most threads a command line asks one launch for (`grugsim kernel --threads`): a
  /// 4096 x 4096 frame, the largest `grugsim run` renders. The model keeps 8 bytes per thread
  /// (completions()); a larger THREAD_COUNT from firmware runs, growing that record as it goes.
  static constexpr uint32_t MAX_LAUNCH_THREADS = 4096u * 4096u;
  /// Where and why a kernel stopped; `cause` uses the FAULT_INFO.CAUSE encoding.
  struct Fault {
    uint32_t core = 0;
    uint32_t warp = 0;
    uint32_t lane = 0;
    uint32_t pc = 0;
    uint32_t cause = 0;
    cpu::FaultReport report;
  };
  /// Totals of one launch.
  struct KernelSummary {
    uint64_t threads = 0;
    uint64_t warp_instructions = 0;
    uint64_t lane_instructions = 0;
    uint64_t lane_accesses = 0;
    uint64_t transactions = 0;
    uint64_t divergences = 0;
    uint64_t loads = 0;               ///< timed mode: warp load instructions
    uint64_t load_latency_cycles = 0; ///< timed mode: their issue-to-data cycles, summed
    double mean_load_latency() const { return loads ? double(load_latency_cycles) / loads : 0.0; }
    /// Active lanes per issued warp instruction over the warp size (1.0: no lane idle).
    double efficiency(uint32_t warp_size) const {
      return warp_instructions ? double(lane_instructions) / double(warp_instructions * warp_size)
                               : 0.0;
    }
  };
  /// Per-function totals (ELF function symbols) since the image was loaded.
  struct FunctionProfile {
    std::string name;
    uint64_t warp_instructions = 0;
    uint64_t lane_instructions = 0;
  };
  /// One launch: where it started, its totals, its cycles (kernel_cycles()), its thread
  /// completions and its own per-function counts.
  struct LaunchRecord {
    uint32_t entry = 0;
    KernelSummary summary;
    uint64_t cycles = 0;
    std::vector<uint64_t> completions;
    std::vector<FunctionProfile> profile;
  };

  /// Stats go into `stats` (the device's group) when given, else into an own root "simt".
  SimtCluster(const SimtParams& params, GlobalMemory& memory, vp::StatGroup* stats,
              const TimingParams& timing = TimingParams());

  /// Analyses the kernel image (basic blocks, post-dominators) and takes its symbols; the
  /// image must already be in memory. Code is decoded from memory on first execution.
  /// Without an image every divergence reconverges at its function's return (correct, slower).
  void load_image(std::shared_ptr<const cpu::ElfImage> image);
  void set_accelerator(AccelPort* accel) { m_accel = accel; }
  /// Starts `threads` threads at `entry` with a0 = arg. A misaligned entry is a fault.
  void launch(uint32_t entry, uint32_t arg, uint32_t threads);
  /// Executes up to `budget` warp instructions; returns how many issued. Timed mode: in
  /// windows of TIMED_WINDOW cycles (every core reaches a window's end before the next).
  uint64_t run(uint64_t budget);
  /// Timed mode: every core issues the warp instructions that start before kernel cycle
  /// `until` (one quantum), in cycle order per core; returns how many issued.
  uint64_t run_until(uint64_t until);
  /// Runs until the kernel completes or faults.
  void run_to_completion();
  static constexpr uint64_t TIMED_WINDOW = 256;
  /// Stops a running kernel without a fault (a reset).
  void abort();

  State state() const { return m_state; }
  bool busy() const { return m_state == State::RUNNING; }
  const std::optional<Fault>& fault() const { return m_fault; }
  const KernelSummary& kernel() const { return m_kernel; }
  /// Timed mode: cycles since the launch until every result issued so far is written (the
  /// slowest core). Functional mode: the issue-slot estimate, each core issuing one warp
  /// instruction per issue_cycles(): ceil(warp instructions / cores) x issue_cycles().
  uint64_t kernel_cycles() const;
  /// Kernel cycle of every thread exit since the launch, in exit order (timed: the issuing
  /// core's cycle; functional: the issue-slot estimate at that instruction).
  const std::vector<uint64_t>& completions() const { return m_completions; }
  std::vector<FunctionProfile> function_profile() const;
  /// Every launch since the image was loaded, in order, the current (or last) one last; empty
  /// before the first.
  std::vector<LaunchRecord> launches() const;
  const SimtParams& params() const { return m_params; }
  SimtCore& core(uint32_t index) { return *m_cores[index]; }
  const ReconvergenceTable& table() const { return m_table; }
  LaneMemory& lane_memory() { return m_mem; }
  cpu::DecodeCache& decode_cache() { return m_dcache; }
  /// Sequential runs translated to host code so far (simt.translate; 0 in timed mode).
  uint64_t translated_runs() const { return m_translator ? m_translator->translated() : 0; }
  /// Timed mode: records a "stall" complete event on `tracks[c]` whenever core c's issue port
  /// was idle for at least `stall_cycles` cycles between two warp instructions (no warp could
  /// issue); kernel cycle k is at `origin_ps + k * cycle_ps` (set_trace_origin() per launch).
  /// nullptr turns it off.
  void set_event_trace(vp::Trace* trace, std::vector<uint32_t> tracks,
                       std::vector<const vp::InitiatorTag*> tags, uint64_t stall_cycles,
                       uint64_t cycle_ps);
  void set_trace_origin(uint64_t origin_ps) { m_event_origin_ps = origin_ps; }
  /// The cycles core `core` took in the current or last launch (timed: its last result;
  /// functional: kernel_cycles()).
  uint64_t core_cycles(uint32_t core) const {
    return core < m_timing.size() ? m_timing[core].finish_cycle() : kernel_cycles();
  }
  /// The name of the kernel at `entry`: its symbol, else "entry_<hex>".
  std::string entry_name(uint32_t entry) const;

  /// Drops DMI pointers and decoded code (after a DMI invalidation or a reload).
  void invalidate_memory();
  vp::StatGroup& stats() { return *m_stats; }

private:
  /// Clears the decode cache and the warps' selections that point into it.
  void clear_decode_cache();
  /// Per-kernel statistics (simt.kernels.<entry symbol>.*).
  struct KernelStats {
    vp::Counter* launches;
    vp::Counter* threads;
    vp::Counter* warp_instructions;
    vp::Counter* lane_instructions;
    vp::Counter* cycles;
  };

  /// What a warp instruction needs from this cluster for the running launch.
  WarpEnv warp_env();
  uint64_t run_functional(uint64_t budget);
  /// The counts of one run_timed() call, over its passes and cores.
  struct TimedPass {
    WarpEnv env;
    uint64_t budget; ///< warp instructions the call may issue
    uint64_t accesses0;
    uint64_t issued = 0, lanes = 0, transactions = 0, divergences = 0;
  };
  /// Timed mode: every core issues the warp instructions that start before `until`, in passes
  /// of simt.interleave_cycles; `window_done` false when `budget` ran out first.
  uint64_t run_timed(uint64_t until, uint64_t budget, bool& window_done);
  /// One core's part of a pass: it issues, in cycle order, what starts before `until`; sets
  /// `core_next` to the cycle it issues at next (NO_THREADS: none). false: out of budget.
  bool run_core_timed(uint32_t core, uint64_t until, TimedPass& pass, uint64_t& core_next);
  /// A warp whose threads all exited takes the next group, or leaves the kernel.
  void retire(Warp& warp);
  /// Adds the counts of one run() to the kernel, stats and profile; ends a finished kernel.
  void account(uint64_t issued, uint64_t lanes, uint64_t transactions, uint64_t divergences,
               uint64_t accesses0);
  KernelStats& kernel_stats(uint32_t entry);
  void deal(Warp& warp);
  void stop_with_fault(Warp& warp, const StepResult& r);
  void stop_at_limit(Warp& warp);
  void flush_profile();
  /// Per-function counters for the functions of m_table (plus "unknown").
  void rebuild_profile();
  std::string lane_name(const Warp& w, uint32_t lane) const;
  /// Functional mode with the trace on: one step() of `w` counted in `t` as run() counts it,
  /// and its trace line.
  StepResult step_traced(Warp& w, const WarpEnv& env, RunTally& t);
  /// The trace line of warp instruction `r` of `w`, the `n`-th of the launch (`cycle`: its
  /// first issue cycle, timed mode; nullptr in functional mode).
  void trace_step(const Warp& w, const StepResult& r, uint64_t n, const uint64_t* cycle);
  /// The stall event of core `core` when its port was idle from `idle` to `start`.
  [[gnu::noinline]] void trace_stall(uint32_t core, uint64_t idle, uint64_t start);

  SimtParams m_params;
  cpu::DecodeCache m_dcache;
  LaneMemory m_mem;
  std::unique_ptr<RunTranslator> m_translator; // functional mode, simt.translate
  GlobalMemory& m_memory;
  ReconvergenceTable m_table;
  std::shared_ptr<const cpu::ElfImage> m_image;
  AccelPort* m_accel = nullptr;
  std::vector<std::unique_ptr<SimtCore>> m_cores;
  TimingParams m_timing_params;
  std::vector<CoreTiming> m_timing; // per core, timed mode only
  // Timed mode, per core x warp slot: the cycle the warp's next instruction could issue
  // (NOT_READY: to be computed; NO_THREADS: none left in this launch).
  std::vector<uint64_t> m_next_issue;
  std::vector<uint32_t> m_rr;        // per core: the warp slot picked last (ties go round robin)
  std::vector<uint8_t> m_settle_all; // per core: every slot is NOT_READY (a new launch)
  static constexpr uint64_t NOT_READY = ~uint64_t{0};
  static constexpr uint64_t NO_THREADS = NOT_READY - 1; // the slot has no live warp
  uint64_t m_window_end = 0;
  uint32_t m_first_core = 0; // timed: the core that runs first in the next pass
  uint64_t m_pass_from = 0;  // timed: the earliest cycle a core issues at in the next pass
  uint32_t m_live_warps = 0; // warp slots with live threads
  std::vector<uint64_t> m_completions;
  KernelStats* m_kstats = nullptr;

  State m_state = State::IDLE;
  std::optional<Fault> m_fault;
  uint32_t m_entry = 0;
  uint32_t m_arg = 0;
  uint32_t m_threads = 0;
  uint32_t m_next_group = 0; // next group of warp_size threads to deal
  uint32_t m_groups = 0;
  KernelSummary m_kernel;
  vp::OutputFile m_trace;             // the warp-instruction trace (nullptr: off)
  vp::Trace* m_event_trace = nullptr; // the Perfetto trace's stall events (nullptr: off)
  std::vector<uint32_t> m_event_tracks;
  std::vector<const vp::InitiatorTag*> m_event_tags;
  uint64_t m_event_stall_cycles = 0;
  uint64_t m_event_cycle_ps = 1000;
  uint64_t m_event_origin_ps = 0;

  // Per-function profile: function index of every code word, local counts flushed to stats.
  uint32_t m_prof_base = 0;
  std::vector<int32_t> m_prof_func;
  std::vector<std::pair<uint32_t, uint32_t>> m_prof_run; // run of words with the same function
  std::vector<uint64_t> m_fn_warp;
  std::vector<uint64_t> m_fn_lane;
  std::vector<uint64_t> m_fn_warp_flushed;
  std::vector<uint64_t> m_fn_lane_flushed;
  // The launches before the current one (launches()), and the per-function counts at the
  // current one's start.
  std::vector<LaunchRecord> m_history;
  std::vector<uint64_t> m_fn_warp_at_launch;
  std::vector<uint64_t> m_fn_lane_at_launch;
  bool m_launched = false; // since the image was loaded
  /// The current launch's record.
  LaunchRecord current_launch() const;

  std::unique_ptr<vp::StatGroup> m_own_stats;
  vp::StatGroup* m_stats;
  vp::StatGroup& m_mem_stats;
  vp::StatGroup* m_kernel_stats_group = nullptr;
  std::map<std::string, KernelStats> m_kernel_stats; // by entry symbol
  vp::StatGroup* m_fn_stats = nullptr;
  std::map<std::string, std::pair<vp::Counter*, vp::Counter*>> m_fn_counters; // by name
  vp::Counter& m_stat_launches;
  vp::Counter& m_stat_warp_insns;
  vp::Counter& m_stat_lane_insns;
  vp::Counter& m_stat_accesses;
  vp::Counter& m_stat_transactions;
  vp::Counter& m_stat_divergences;
  vp::Counter& m_stat_faults;
  vp::Counter& m_stat_loads;
  vp::Counter& m_stat_load_latency;
  std::vector<vp::Counter*> m_stat_fn_warp;
  std::vector<vp::Counter*> m_stat_fn_lane;
};

} // namespace simt
