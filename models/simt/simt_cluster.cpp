#include "models/simt/simt_cluster.h"

#include "firmware/include/simt.h"
#include "models/simt/generated/simt_regs.h"
#include "tlm/log.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

namespace simt {

namespace {

/// A stat name from a symbol: no '.' or whitespace.
std::string stat_name(std::string name) {
  for (char& c : name)
    if (c == '.' || std::isspace(static_cast<unsigned char>(c)))
      c = '_';
  return name;
}

uint32_t fault_cause(cpu::Exception e) {
  switch (e) {
  case cpu::Exception::ILLEGAL_INSN:
    return simt_regs::FAULT_INFO_CAUSE_ILLEGAL_INSTRUCTION;
  case cpu::Exception::INSN_MISALIGNED:
  case cpu::Exception::LOAD_MISALIGNED:
  case cpu::Exception::STORE_MISALIGNED:
    return simt_regs::FAULT_INFO_CAUSE_MISALIGNED;
  case cpu::Exception::INSN_ACCESS:
  case cpu::Exception::LOAD_ACCESS:
  case cpu::Exception::STORE_ACCESS:
    return simt_regs::FAULT_INFO_CAUSE_ACCESS_FAULT;
  case cpu::Exception::BREAKPOINT:
  case cpu::Exception::ECALL_M:
    return simt_regs::FAULT_INFO_CAUSE_ECALL;
  }
  return simt_regs::FAULT_INFO_CAUSE_ILLEGAL_INSTRUCTION;
}

} // namespace

SimtCluster::SimtCluster(const SimtParams& params, GlobalMemory& memory, vp::StatGroup* stats,
                         const TimingParams& timing)
    : m_params((params.validate(), params)),
      m_dcache(0, 0xfffff000u,
               [this](uint32_t addr, uint32_t& word) { return m_mem.fetch(addr, word); }),
      m_mem(m_params, memory, m_dcache), m_memory(memory),
      m_own_stats(stats ? nullptr : std::make_unique<vp::StatGroup>("simt")),
      m_stats(stats ? stats : m_own_stats.get()), m_mem_stats(m_stats->child("mem")),
      m_stat_launches(m_stats->counter("launches", "launches", "kernel launches")),
      m_stat_warp_insns(
          m_stats->counter("warp_instructions", "instructions", "warp instructions issued")),
      m_stat_lane_insns(m_stats->counter("lane_instructions", "instructions",
                                         "instructions executed by active lanes")),
      m_stat_accesses(
          m_mem_stats.counter("lane_accesses", "accesses", "loads and stores of active lanes")),
      m_stat_transactions(m_mem_stats.counter("transactions", "transactions",
                                              "coalesced memory transactions (one per distinct "
                                              "segment per warp instruction)")),
      m_stat_divergences(m_stats->counter("divergences", "branches",
                                          "warp instructions after which lanes diverged")),
      m_stat_faults(m_stats->counter("faults", "kernels", "kernels stopped by a fault")),
      m_stat_loads(m_mem_stats.counter("load_instructions", "instructions",
                                       "timed mode: warp load instructions")),
      m_stat_load_latency(m_mem_stats.counter("load_latency_cycles", "cycles",
                                              "timed mode: issue-to-data cycles of the warp "
                                              "loads, summed")) {
  m_stats->formula("efficiency", "ratio",
                   "SIMT efficiency: active lanes per issued warp instruction / warp size", [this] {
                     const double w = double(m_stat_warp_insns.value());
                     return w ? double(m_stat_lane_insns.value()) / (w * m_params.warp_size) : 0.0;
                   });
  if (!m_params.trace_path.empty())
    m_trace = vp::open_output_file("simt.trace", m_params.trace_path, "simt cluster", 1 << 20);
  m_mem_stats.formula("transactions_per_access", "ratio", "coalesced transactions per lane access",
                      [this] {
                        const double a = double(m_stat_accesses.value());
                        return a ? double(m_stat_transactions.value()) / a : 0.0;
                      });
  m_mem_stats.formula("mean_load_latency", "cycles",
                      "timed mode: mean issue-to-data cycles of a warp load", [this] {
                        const double n = double(m_stat_loads.value());
                        return n ? double(m_stat_load_latency.value()) / n : 0.0;
                      });
  for (uint32_t c = 0; c < m_params.cores; ++c)
    m_cores.push_back(std::make_unique<SimtCore>(c, m_params));
  if (m_params.translate && !m_params.timed && RunTranslator::available())
    m_translator = std::make_unique<RunTranslator>(
        m_mem, m_dcache, m_params.reconvergence == Reconvergence::MINSP_PC);
  m_timing_params = timing;
  m_timing_params.issue_cycles = m_params.issue_cycles();
  rebuild_profile(); // no image yet: everything counts as "unknown"
}

void SimtCluster::load_image(std::shared_ptr<const cpu::ElfImage> image) {
  m_image = std::move(image);
  m_table = m_image ? ReconvergenceTable(*m_image) : ReconvergenceTable();
  clear_decode_cache();
  rebuild_profile();
}

void SimtCluster::rebuild_profile() {
  // Function index of every word between the first and last function.
  const auto& fns = m_table.functions();
  m_prof_func.clear();
  m_prof_base = fns.empty() ? 0 : fns.front().addr;
  if (!fns.empty()) {
    const uint32_t end = fns.back().addr + fns.back().size;
    m_prof_func.assign((end - m_prof_base) / 4, -1);
    for (size_t i = 0; i < fns.size(); ++i)
      for (uint32_t a = fns[i].addr; a < fns[i].addr + fns[i].size; a += 4)
        m_prof_func[(a - m_prof_base) / 4] = static_cast<int32_t>(i);
  }
  m_prof_run.assign(m_prof_func.size(), {0, 0});
  for (uint32_t w = 0; w < m_prof_func.size();) {
    uint32_t e = w + 1;
    while (e < m_prof_func.size() && m_prof_func[e] == m_prof_func[w])
      ++e;
    for (uint32_t k = w; k < e; ++k)
      m_prof_run[k] = {w, e};
    w = e;
  }
  m_fn_warp.assign(fns.size() + 1, 0); // last: code outside any function
  m_fn_lane.assign(fns.size() + 1, 0);
  m_fn_warp_flushed.assign(fns.size() + 1, 0);
  m_fn_lane_flushed.assign(fns.size() + 1, 0);
  m_history.clear();
  m_launched = false;
  m_stat_fn_warp.clear();
  m_stat_fn_lane.clear();
  if (!m_fn_stats)
    m_fn_stats = &m_stats->child("functions");
  for (size_t i = 0; i <= fns.size(); ++i) {
    const std::string name = i < fns.size() ? stat_name(fns[i].name) : std::string("unknown");
    auto it = m_fn_counters.find(name);
    if (it == m_fn_counters.end()) {
      vp::StatGroup& g = m_fn_stats->child(name);
      vp::Counter& w = g.counter("warp_instructions", "instructions", "warp instructions issued");
      vp::Counter& l =
          g.counter("lane_instructions", "instructions", "instructions executed by active lanes");
      g.formula(
          "efficiency", "ratio", "active lanes per warp instruction / warp size", [&w, &l, this] {
            return w.value() ? double(l.value()) / (double(w.value()) * m_params.warp_size) : 0.0;
          });
      it = m_fn_counters.emplace(name, std::make_pair(&w, &l)).first;
    }
    m_stat_fn_warp.push_back(it->second.first);
    m_stat_fn_lane.push_back(it->second.second);
  }
}

std::string SimtCluster::entry_name(uint32_t entry) const {
  const cpu::ElfImage::Symbol* sym = m_image ? m_image->symbol_at(entry) : nullptr;
  return sym && sym->addr == entry ? stat_name(sym->name) : fmt::format("entry_{:08x}", entry);
}

void SimtCluster::set_event_trace(vp::Trace* trace, std::vector<uint32_t> tracks,
                                  std::vector<const vp::InitiatorTag*> tags, uint64_t stall_cycles,
                                  uint64_t cycle_ps) {
  m_event_trace = trace;
  m_event_tracks = std::move(tracks);
  m_event_tags = std::move(tags);
  m_event_stall_cycles = std::max<uint64_t>(1, stall_cycles);
  m_event_cycle_ps = cycle_ps;
}

SimtCluster::KernelStats& SimtCluster::kernel_stats(uint32_t entry) {
  const std::string name = entry_name(entry);
  auto it = m_kernel_stats.find(name);
  if (it != m_kernel_stats.end())
    return it->second;
  if (!m_kernel_stats_group)
    m_kernel_stats_group = &m_stats->child("kernels");
  vp::StatGroup& g = m_kernel_stats_group->child(name);
  KernelStats k{};
  k.launches = &g.counter("launches", "launches", "launches of this kernel entry");
  k.threads = &g.counter("threads", "threads", "threads launched");
  k.warp_instructions = &g.counter("warp_instructions", "instructions", "warp instructions issued");
  k.lane_instructions =
      &g.counter("lane_instructions", "instructions", "instructions executed by active lanes");
  k.cycles = &g.counter("cycles", "cycles",
                        "simulated cycles of the launches (functional: the issue-slot estimate)");
  const vp::Counter* w = k.warp_instructions;
  const vp::Counter* l = k.lane_instructions;
  g.formula("efficiency", "ratio", "active lanes per warp instruction / warp size", [w, l, this] {
    return w->value() ? double(l->value()) / (double(w->value()) * m_params.warp_size) : 0.0;
  });
  return m_kernel_stats.emplace(name, k).first->second;
}

void SimtCluster::launch(uint32_t entry, uint32_t arg, uint32_t threads) {
  abort();
  if (m_launched) // the last launch goes into the history
    m_history.push_back(current_launch());
  m_launched = true;
  m_fn_warp_at_launch = m_fn_warp;
  m_fn_lane_at_launch = m_fn_lane;
  m_fault.reset();
  m_kernel = KernelSummary{};
  m_kernel.threads = threads;
  m_entry = entry;
  m_arg = arg;
  m_threads = threads;
  m_groups = (threads + m_params.warp_size - 1) / m_params.warp_size;
  m_next_group = 0;
  m_completions.clear();
  m_completions.reserve(std::min(threads, MAX_LAUNCH_THREADS)); // not 32 GiB for 2^32 - 1
  m_mem.set_bus(m_params.timed && m_memory.timed_transactions());
  m_mem.set_accounting(m_memory.counts_traffic());
  m_timing.clear();
  m_window_end = TIMED_WINDOW;
  m_first_core = 0;
  m_pass_from = 0;
  if (m_params.timed) {
    const auto uses = std::make_shared<CoreTiming::UseTable>(); // every core runs the kernel
    for (uint32_t c = 0; c < m_params.cores; ++c)
      m_timing.emplace_back(m_timing_params, m_params.warps_per_core, uses);
    m_next_issue.assign(size_t{m_params.cores} * m_params.warps_per_core, NOT_READY);
    m_rr.assign(m_params.cores, m_params.warps_per_core - 1);
    m_settle_all.assign(m_params.cores, 1);
  }
  if (m_trace)
    fmt::print(m_trace.get(), "# launch at 0x{:08x}: {} threads, arg 0x{:08x}\n", entry, threads,
               arg);
  ++m_stat_launches;
  m_kstats = &kernel_stats(entry);
  ++*m_kstats->launches;
  *m_kstats->threads += threads;
  m_state = State::RUNNING;
  if (entry & 3) {
    Fault f;
    f.pc = entry;
    f.cause = simt_regs::FAULT_INFO_CAUSE_MISALIGNED;
    f.report.kind = "instruction address misaligned";
    f.report.core = "simt launch";
    f.report.pc = entry;
    f.report.tval = entry;
    f.report.detail = "ENTRY_PC must be 4-byte aligned";
    m_fault = f;
    m_state = State::FAULT;
    ++m_stat_faults;
    vp::log_error("simt", "{}", f.report.to_string());
    if (m_trace)
      fmt::print(m_trace.get(), "# {}\n", f.report.to_string());
    return;
  }
  // Deal groups to warps: launch warp g runs on core g % cores.
  m_live_warps = 0;
  for (uint32_t slot = 0; slot < m_params.warps_per_core; ++slot)
    for (uint32_t c = 0; c < m_params.cores; ++c)
      deal(m_cores[c]->warp(slot));
  if (m_threads == 0)
    m_state = State::DONE;
}

void SimtCluster::deal(Warp& warp) {
  if (m_next_group >= m_groups)
    return;
  const uint32_t first = m_next_group++ * m_params.warp_size;
  const uint32_t n = std::min(m_params.warp_size, m_threads - first);
  const uint32_t mask = n == 32 ? 0xffffffffu : (1u << n) - 1;
  warp.launch(m_entry, m_arg, SIMT_STACK_VBASE + SIMT_STACK_VSIZE, first, mask);
  ++m_live_warps;
}

void SimtCluster::retire(Warp& w) {
  --m_live_warps;
  if (!m_timing.empty()) // the slot's next threads start when the last ones left
    m_timing[w.core()].start_warp(w.index(), m_timing[w.core()].warp_next(w.index()));
  deal(w);
}

void SimtCluster::abort() {
  for (auto& c : m_cores)
    for (uint32_t w = 0; w < c->num_warps(); ++w)
      c->warp(w).stop();
  m_live_warps = 0;
  if (m_state == State::RUNNING)
    m_state = State::IDLE;
}

uint64_t SimtCluster::run(uint64_t budget) {
  if (m_state != State::RUNNING)
    return 0;
  if (!m_params.timed)
    return run_functional(budget);
  uint64_t issued = 0;
  while (m_state == State::RUNNING && issued < budget) {
    bool window_done = false;
    issued += run_timed(m_window_end, budget - issued, window_done);
    if (window_done)
      m_window_end += TIMED_WINDOW;
  }
  return issued;
}

uint64_t SimtCluster::run_until(uint64_t until) {
  if (m_state != State::RUNNING)
    return 0;
  if (!m_params.timed)
    return run_functional(~uint64_t{0});
  bool window_done = false;
  return run_timed(until, ~uint64_t{0}, window_done);
}

WarpEnv SimtCluster::warp_env() {
  return WarpEnv{m_dcache,  m_mem,          m_translator.get(),
                 m_table,   m_accel,        m_params.reconvergence,
                 m_threads, m_params.cores, m_params.warps_per_core};
}

uint64_t SimtCluster::run_functional(uint64_t budget) {
  const WarpEnv env = warp_env();
  const uint64_t accesses0 = m_mem.lane_accesses();
  const uint64_t limit = m_params.max_instructions;
  const uint64_t cores = m_params.cores, issue_cycles = m_params.issue_cycles();
  RunTally t;
  t.prof_func = m_prof_func.data();
  t.prof_run = m_prof_run.data();
  t.prof_words = static_cast<uint32_t>(m_prof_func.size());
  t.prof_base = m_prof_base;
  t.nfunc = static_cast<uint32_t>(m_fn_warp.size() - 1);
  t.fn_warp = m_fn_warp.data();
  t.fn_lane = m_fn_lane.data();
  while (t.issued < budget && m_state == State::RUNNING && m_live_warps) {
    for (uint32_t c = 0; c < cores; ++c) {
      Warp* w = m_cores[c]->schedule();
      if (!w)
        continue;
      m_memory.set_source(c);
      // The picked warp issues up to a slice of instructions (1: instruction-level round robin).
      for (uint64_t k = 0; k < m_params.slice_instructions && t.issued < budget;) {
        if (limit && m_kernel.warp_instructions + t.issued >= limit) {
          stop_at_limit(*w);
          break;
        }
        uint64_t n = std::min<uint64_t>(m_params.slice_instructions - k, budget - t.issued);
        if (limit)
          n = std::min(n, limit - (m_kernel.warp_instructions + t.issued));
        const uint64_t before = t.issued;
        const StepResult r =
            m_trace ? step_traced(*w, env, t) : w->run(env, static_cast<uint32_t>(n), t);
        k += std::max<uint64_t>(t.issued - before, 1);
        if (r.kind == StepResult::Kind::FAULT) {
          stop_with_fault(*w, r);
          break;
        }
        if (r.kind == StepResult::Kind::ISSUED && r.exited) {
          // The issue-slot estimate of the kernel's cycles at this instruction.
          const uint64_t at =
              (m_kernel.warp_instructions + t.issued + cores - 1) / cores * issue_cycles;
          m_completions.insert(m_completions.end(), size_t{lanes_in(r.exited)}, at);
        }
        if (w->done()) {
          retire(*w);
          break;
        }
      }
      if (m_state != State::RUNNING)
        break;
    }
  }
  account(t.issued, t.lanes, t.transactions, t.divergences, accesses0);
  return t.issued;
}

StepResult SimtCluster::step_traced(Warp& w, const WarpEnv& env, RunTally& t) {
  StepResult r;
  w.step(env, 0, r);
  if (r.kind != StepResult::Kind::ISSUED)
    return r;
  const uint32_t active = lanes_in(r.mask);
  ++t.issued;
  t.lanes += active;
  t.transactions += r.transactions;
  t.divergences += r.diverged;
  const uint32_t off = (r.pc - t.prof_base) / 4;
  const int32_t f = off < t.prof_words ? t.prof_func[off] : -1;
  const uint32_t fi = f < 0 ? t.nfunc : static_cast<uint32_t>(f);
  ++t.fn_warp[fi];
  t.fn_lane[fi] += active;
  trace_step(w, r, m_kernel.warp_instructions + t.issued, nullptr);
  return r;
}

void SimtCluster::trace_step(const Warp& w, const StepResult& r, uint64_t n,
                             const uint64_t* cycle) {
  std::string line = fmt::format(
      "{:>9} core {} warp {} 0x{:08x} (0x{:08x}) {}  lanes 0x{:0{}x}", n, w.core(), w.index(), r.pc,
      r.insn->raw, cpu::disassemble(*r.insn, r.pc), r.mask, (m_params.warp_size + 3) / 4);
  if (r.transactions)
    line += fmt::format("  transactions {}", r.transactions);
  if (r.diverged)
    line += "  diverged";
  if (r.exited)
    line += fmt::format("  exited 0x{:0{}x}", r.exited, (m_params.warp_size + 3) / 4);
  if (cycle)
    line += fmt::format("  cycle {}", *cycle);
  line += '\n';
  std::fputs(line.c_str(), m_trace.get());
}

void SimtCluster::account(uint64_t issued, uint64_t lanes, uint64_t transactions,
                          uint64_t divergences, uint64_t accesses0) {
  m_kernel.warp_instructions += issued;
  m_kernel.lane_instructions += lanes;
  m_kernel.transactions += transactions;
  m_kernel.divergences += divergences;
  m_kernel.lane_accesses += m_mem.lane_accesses() - accesses0;
  m_stat_warp_insns += issued;
  m_stat_lane_insns += lanes;
  m_stat_transactions += transactions;
  m_stat_divergences += divergences;
  m_stat_accesses += m_mem.lane_accesses() - accesses0;
  if (m_kstats) {
    *m_kstats->warp_instructions += issued;
    *m_kstats->lane_instructions += lanes;
  }
  flush_profile();
  if (m_state == State::RUNNING && m_live_warps == 0 && m_next_group >= m_groups)
    m_state = State::DONE;
  if (m_state != State::RUNNING && m_kstats) {
    // The kernel ended (done or fault): its cycles and timed-load totals.
    *m_kstats->cycles += kernel_cycles();
    m_stat_loads += m_kernel.loads;
    m_stat_load_latency += m_kernel.load_latency_cycles;
    m_kstats = nullptr;
  }
  if (m_state == State::DONE && issued)
    vp::log_info(
        "simt", "kernel at {:#010x} done: {} threads, {} warp instructions, efficiency {:.3f}",
        m_entry, m_threads, m_kernel.warp_instructions, m_kernel.efficiency(m_params.warp_size));
}

uint64_t SimtCluster::kernel_cycles() const {
  if (!m_params.timed) {
    const uint64_t cores = m_params.cores;
    return (m_kernel.warp_instructions + cores - 1) / cores * m_params.issue_cycles();
  }
  uint64_t c = 0;
  for (const CoreTiming& t : m_timing)
    c = std::max(c, t.finish_cycle());
  return c;
}

void SimtCluster::run_to_completion() {
  while (m_state == State::RUNNING)
    run(1u << 20);
}

void SimtCluster::flush_profile() {
  for (size_t i = 0; i < m_fn_warp.size(); ++i) {
    m_stat_fn_warp[i]->add(m_fn_warp[i] - m_fn_warp_flushed[i]);
    m_stat_fn_lane[i]->add(m_fn_lane[i] - m_fn_lane_flushed[i]);
    m_fn_warp_flushed[i] = m_fn_warp[i];
    m_fn_lane_flushed[i] = m_fn_lane[i];
  }
}

std::vector<SimtCluster::FunctionProfile> SimtCluster::function_profile() const {
  std::vector<FunctionProfile> out;
  const auto& fns = m_table.functions();
  for (size_t i = 0; i < m_fn_warp.size(); ++i)
    out.push_back(
        {i < fns.size() ? fns[i].name : std::string("unknown"), m_fn_warp[i], m_fn_lane[i]});
  return out;
}

SimtCluster::LaunchRecord SimtCluster::current_launch() const {
  LaunchRecord r;
  r.entry = m_entry;
  r.summary = m_kernel;
  r.cycles = kernel_cycles();
  r.completions = m_completions;
  r.profile = function_profile();
  for (size_t i = 0; i < r.profile.size() && i < m_fn_warp_at_launch.size(); ++i) {
    r.profile[i].warp_instructions -= m_fn_warp_at_launch[i];
    r.profile[i].lane_instructions -= m_fn_lane_at_launch[i];
  }
  return r;
}

std::vector<SimtCluster::LaunchRecord> SimtCluster::launches() const {
  std::vector<LaunchRecord> out = m_history;
  if (m_launched)
    out.push_back(current_launch());
  return out;
}

std::string SimtCluster::lane_name(const Warp& w, uint32_t lane) const {
  return fmt::format("simt core {} warp {} lane {} (thread {})", w.core(), w.index(), lane,
                     w.first_thread() + lane);
}

void SimtCluster::stop_with_fault(Warp& w, const StepResult& r) {
  const cpu::HartState& s = w.lanes()[r.lane];
  const cpu::Decoded* d = m_dcache.lookup(r.pc);
  const bool have_insn = d && !(d->flags & cpu::DECODED_FETCH_FAULT);
  const uint32_t raw = have_insn ? d->raw : 0;
  Fault f;
  f.core = w.core();
  f.warp = w.index();
  f.lane = r.lane;
  f.pc = r.pc;
  f.cause = r.bus_error ? simt_regs::FAULT_INFO_CAUSE_BUS_ERROR : fault_cause(r.cause);
  f.report = cpu::make_fault_report(lane_name(w, r.lane), s, r.cause, r.tval,
                                    have_insn ? &raw : nullptr, m_image.get(), w.fault_detail());
  m_fault = f;
  abort();
  m_state = State::FAULT;
  ++m_stat_faults;
  vp::log_error("simt", "{}", m_fault->report.to_string());
  if (m_trace)
    fmt::print(m_trace.get(), "# {}\n", m_fault->report.to_string());
}

void SimtCluster::stop_at_limit(Warp& w) {
  const uint32_t live = w.live_mask();
  const uint32_t lane = live ? static_cast<uint32_t>(__builtin_ctz(live)) : 0;
  const uint32_t pc = w.stack().empty() ? w.lanes()[lane].pc : w.stack().back().pc;
  const cpu::Decoded* d = m_dcache.lookup(pc);
  Fault f;
  f.core = w.core();
  f.warp = w.index();
  f.lane = lane;
  f.pc = pc;
  f.cause = simt_regs::FAULT_INFO_CAUSE_LIMIT;
  f.report.kind = "instruction limit reached";
  f.report.core = lane_name(w, lane);
  f.report.pc = pc;
  if (d && !(d->flags & cpu::DECODED_FETCH_FAULT)) {
    f.report.insn = d->raw;
    f.report.insn_valid = true;
    f.report.disasm = cpu::disassemble(*d, pc);
  }
  if (m_image)
    f.report.where = m_image->symbolize(pc);
  f.report.detail = fmt::format("runaway: {} warp instructions (simt.max_instructions)",
                                m_params.max_instructions);
  m_fault = f;
  abort();
  m_state = State::FAULT;
  ++m_stat_faults;
  vp::log_error("simt", "{}", m_fault->report.to_string());
  if (m_trace)
    fmt::print(m_trace.get(), "# {}\n", m_fault->report.to_string());
}

void SimtCluster::invalidate_memory() {
  m_mem.invalidate();
  clear_decode_cache();
}

void SimtCluster::clear_decode_cache() {
  m_dcache.clear();
  for (auto& core : m_cores) // their kept selections point into the decode cache
    for (uint32_t w = 0; w < m_params.warps_per_core; ++w)
      core->warp(w).forget_selection();
}

} // namespace simt
