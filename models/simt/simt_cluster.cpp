#include "models/simt/simt_cluster.h"

#include "firmware/include/simt.h"
#include "models/simt/generated/simt_regs.h"
#include "tlm/log.h"

#include <fmt/format.h>

#include <algorithm>

namespace simt {

namespace {

std::unique_ptr<vp::StatGroup> make_group(vp::StatGroup* parent) {
  return parent ? std::make_unique<vp::StatGroup>(*parent, "simt")
                : std::make_unique<vp::StatGroup>("simt");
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

SimtCluster::SimtCluster(const SimtParams& params, GlobalMemory& memory,
                         vp::StatGroup* stats_parent, const TimingParams& timing)
    : m_params((params.validate(), params)),
      m_dcache(0, 0xfffff000u,
               [this](uint32_t addr, uint32_t& word) { return m_mem.fetch(addr, word); }),
      m_mem(m_params, memory, m_dcache), m_stats(make_group(stats_parent)),
      m_mem_stats(m_stats->child("mem")),
      m_stat_kernels(m_stats->counter("kernels", "launches", "kernel launches")),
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
      m_stat_faults(m_stats->counter("faults", "kernels", "kernels stopped by a fault")) {
  m_stats->formula("efficiency", "ratio",
                   "SIMT efficiency: active lanes per issued warp instruction / warp size", [this] {
                     const double w = double(m_stat_warp_insns.value());
                     return w ? double(m_stat_lane_insns.value()) / (w * m_params.warp_size) : 0.0;
                   });
  m_mem_stats.formula("transactions_per_access", "ratio", "coalesced transactions per lane access",
                      [this] {
                        const double a = double(m_stat_accesses.value());
                        return a ? double(m_stat_transactions.value()) / a : 0.0;
                      });
  for (uint32_t c = 0; c < m_params.cores; ++c)
    m_cores.push_back(std::make_unique<SimtCore>(c, m_params));
  m_timing_params = timing;
  m_timing_params.issue_cycles = m_params.issue_cycles();
  rebuild_profile(); // no image yet: everything counts as "unknown"
}

void SimtCluster::load_image(std::shared_ptr<const cpu::ElfImage> image) {
  m_image = std::move(image);
  m_table = m_image ? ReconvergenceTable(*m_image) : ReconvergenceTable();
  m_dcache.clear();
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
  m_fn_warp.assign(fns.size() + 1, 0); // last: code outside any function
  m_fn_lane.assign(fns.size() + 1, 0);
  m_fn_warp_flushed.assign(fns.size() + 1, 0);
  m_fn_lane_flushed.assign(fns.size() + 1, 0);
  m_stat_fn_warp.clear();
  m_stat_fn_lane.clear();
  if (!m_fn_stats)
    m_fn_stats = &m_stats->child("functions");
  for (size_t i = 0; i <= fns.size(); ++i) {
    const std::string name = i < fns.size() ? fns[i].name : std::string("unknown");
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

void SimtCluster::launch(uint32_t entry, uint32_t arg, uint32_t threads) {
  abort();
  m_fault.reset();
  m_kernel = KernelSummary{};
  m_kernel.threads = threads;
  m_entry = entry;
  m_arg = arg;
  m_threads = threads;
  m_groups = (threads + m_params.warp_size - 1) / m_params.warp_size;
  m_next_group = 0;
  m_timing.clear();
  if (m_params.timed)
    for (uint32_t c = 0; c < m_params.cores; ++c)
      m_timing.emplace_back(m_timing_params, m_params.warps_per_core);
  ++m_stat_kernels;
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
    return;
  }
  // Deal groups to warps: launch warp g runs on core g % cores.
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
}

void SimtCluster::abort() {
  for (auto& c : m_cores)
    for (uint32_t w = 0; w < c->num_warps(); ++w)
      c->warp(w).stop();
  if (m_state == State::RUNNING)
    m_state = State::IDLE;
}

uint64_t SimtCluster::run(uint64_t budget) {
  if (m_state != State::RUNNING)
    return 0;
  const WarpEnv env{m_dcache,
                    m_mem,
                    m_table,
                    m_accel,
                    m_params.reconvergence,
                    m_threads,
                    m_params.cores,
                    m_params.warps_per_core};
  const uint64_t accesses0 = m_mem.lane_accesses();
  uint64_t issued = 0, lanes = 0, transactions = 0, divergences = 0;
  const uint64_t limit = m_params.max_instructions;
  const auto nfunc = static_cast<uint32_t>(m_fn_warp.size() - 1);
  bool any = true;
  while (issued < budget && m_state == State::RUNNING && any) {
    any = false;
    for (auto& core : m_cores) {
      Warp* w = core->schedule();
      if (!w)
        continue;
      // The picked warp issues up to a slice of instructions (1: instruction-level round robin).
      for (uint32_t k = 0; k < m_params.slice_instructions && issued < budget; ++k) {
        if (limit && m_kernel.warp_instructions + issued >= limit) {
          m_kernel.warp_instructions += issued;
          issued = 0;
          stop_at_limit(*w);
          break;
        }
        const StepResult r = w->step(env);
        if (r.kind == StepResult::Kind::FAULT) {
          stop_with_fault(*w, r);
          break;
        }
        if (r.kind == StepResult::Kind::ISSUED) {
          any = true;
          if (!m_timing.empty())
            m_timing[w->core()].issue(w->index(), *r.insn, r.transactions, r.accel_cycles);
          const auto active = static_cast<uint32_t>(__builtin_popcount(r.mask));
          ++issued;
          lanes += active;
          transactions += r.transactions;
          divergences += r.diverged;
          const uint32_t off = (r.pc - m_prof_base) / 4;
          const int32_t f = off < m_prof_func.size() ? m_prof_func[off] : -1;
          const uint32_t fi = f < 0 ? nfunc : static_cast<uint32_t>(f);
          ++m_fn_warp[fi];
          m_fn_lane[fi] += active;
        }
        if (w->done()) {
          if (!m_timing.empty()) // the slot's next threads start when the last ones left
            m_timing[w->core()].start_warp(w->index(), m_timing[w->core()].warp_next(w->index()));
          deal(*w);
          any = true;
          break;
        }
      }
      if (m_state != State::RUNNING)
        break;
    }
  }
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
  flush_profile();
  if (m_state == State::RUNNING && !any)
    m_state = State::DONE;
  if (m_state == State::DONE)
    vp::log_info(
        "simt", "kernel at {:#010x} done: {} threads, {} warp instructions, efficiency {:.3f}",
        m_entry, m_threads, m_kernel.warp_instructions, m_kernel.efficiency(m_params.warp_size));
  return issued;
}

uint64_t SimtCluster::kernel_cycles() const {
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
}

void SimtCluster::invalidate_memory() {
  m_mem.invalidate();
  m_dcache.clear();
}

} // namespace simt
