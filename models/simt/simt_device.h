#pragma once
/// The SIMT cluster as a platform device: the launch registers (simt_regs.rdl,
/// docs/registers/simt.md), the completion interrupt and the cluster's bus port. A START runs
/// the kernel on the SimtCluster in this module's thread, a quantum at a time
/// (simt.quantum_instructions in functional mode, simt.quantum_cycles timed), simulated time
/// catching up after each. Lanes reach memory through DMI pages (functional) or one timed
/// b_transport per coalesced transaction at the issuing core's cycle. Modes: docs/simt.md.

#include "models/cpu/elf_image.h"
#include "models/grug/trav_if.h"
#include "models/simt/global_memory.h"
#include "models/simt/grug_accel.h"
#include "models/simt/simt_cluster.h"
#include "models/simt/simt_params.h"
#include "tlm/config.h"
#include "tlm/cycle_clock.h"
#include "tlm/device.h"
#include "tlm/initiator.h"
#include "tlm/memory.h"
#include "tlm/register_bank.h"
#include "tlm/stats.h"
#include "tlm/trace.h"

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>

#include <cstdint>
#include <memory>
#include <string>

namespace simt {

struct SimtDeviceParams {
  SimtParams cluster;
  TimingParams timing; ///< used when cluster.timed
  sc_core::sc_time cycle = sc_core::sc_time(1, sc_core::SC_NS);
  uint64_t quantum_instructions = 4096; ///< functional: warp instructions between synchronisations
  static constexpr uint64_t DEFAULT_QUANTUM_CYCLES = 256;
  /// Timed: kernel cycles between synchronisations.
  uint64_t quantum_cycles = DEFAULT_QUANTUM_CYCLES;
  uint32_t register_latency = 1; ///< cycles per register access

  /// Declares and reads the simt.* keys; `cycle` is the platform clock.
  /// `timed` (the platform's platform.mode) selects the timed cores: issue port, per-class
  /// latencies and a scoreboard (simt.latency.*, simt.memory_latency); else issue slots only.
  static SimtDeviceParams from_config(vp::Config& config, const sc_core::sc_time& cycle,
                                      bool timed = false);
};

class SimtDevice : public vp::Device, private GlobalMemory {
  SimtDeviceParams m_params;
  sc_core::sc_event m_start;
  sc_core::sc_event m_irq_update;
  bool m_launch_pending = false;
  vp::Counter* m_stat_cycles;
  std::unique_ptr<SimtCluster> m_cluster;
  std::unique_ptr<GrugAccel> m_grug; // when trav_out is bound
  sc_core::sc_time m_kernel_start;   // simulated time of the running kernel's cycle 0
  tlm::tlm_generic_payload m_tx;     // timed lane transactions
  vp::CycleClock m_clock;
  uint64_t m_kernel_start_cycle = 0; // m_kernel_start in cycles, when m_kernel_aligned
  bool m_kernel_aligned = false;     // m_kernel_start is a whole number of cycles
  vp::Memory* m_dmi_account = nullptr;
  uint64_t m_dmi_account_base = 0;
  // Per-core initiator tags ("simt.core3") on the lanes' transactions, and the core whose
  // accesses come now (GlobalMemory::set_source).
  std::vector<std::unique_ptr<vp::InitiatorTag>> m_core_tags;
  vp::InitiatorTag* m_source_tag = nullptr;
  vp::Trace* m_trace = nullptr;
  std::vector<uint32_t> m_core_tracks; // per core, in m_trace
  uint64_t m_cycle_ps = 1000;

  void run();
  void write_ctrl(uint32_t old_value, uint32_t new_value);
  /// Register handlers and the run thread request a new level; drive_irq() (a method, the
  /// line's only driver) writes it.
  void update_irq(uint32_t old_value = 0, uint32_t new_value = 0);
  void drive_irq();
  void finish();
  // GlobalMemory: the bus.
  uint8_t* dmi_page(uint32_t page_addr) override;
  cpu::MemStatus access(uint32_t addr, void* data, unsigned size, bool is_write,
                        AccessError& error) override;
  bool fetch_word(uint32_t addr, uint32_t& word) override;
  bool timed_transactions() const override { return m_params.cluster.timed; }
  cpu::MemStatus transaction(uint32_t addr, uint8_t* data, const uint8_t* byte_enable,
                             unsigned size, bool is_write, uint64_t cycle, uint64_t& done,
                             AccessError& error) override;
  void account(uint32_t addr, uint32_t bytes, bool is_read) override;
  bool counts_traffic() const override { return m_dmi_account != nullptr; }
  void set_source(uint32_t core) override { m_source_tag = m_core_tags[core].get(); }
  void invalidate_direct_mem_ptr(sc_dt::uint64 start, sc_dt::uint64 end);
  void end_of_elaboration() override;

public:
  tlm_utils::simple_initiator_socket<SimtDevice> bus; ///< lanes' loads, stores, fetches
  /// Completion interrupt: high while (IRQ_STATUS & IRQ_ENABLE) != 0. Optional.
  sc_core::sc_port<sc_core::sc_signal_inout_if<bool>, 1, sc_core::SC_ZERO_OR_MORE_BOUND> irq;
  /// The GrUG unit (optional): custom-0 instructions of every core go there through a
  /// GrugAccel; unbound, they are illegal instructions.
  sc_core::sc_port<grug::TravIf, 1, sc_core::SC_ZERO_OR_MORE_BOUND> trav_out;

  SC_HAS_PROCESS(SimtDevice);
  /// Stats go under `stats_parent` (child named like the module), else into an own root.
  SimtDevice(const sc_core::sc_module_name& name, const SimtDeviceParams& params,
             vp::StatGroup* stats_parent = nullptr);

  /// The kernel image (already in memory): its CFG gives the reconvergence points, its
  /// symbols the fault reports and per-function statistics.
  void load_image(std::shared_ptr<const cpu::ElfImage> image);
  /// Functional mode: the lanes' DMI traffic to bus addresses [base, base + memory size) is
  /// reported to `memory` (vp::Memory::account), so its region, module and per-core byte
  /// counts cover every mode. The platform passes its global memory and the bus base it is mapped
  /// at.
  void account_dmi_to(vp::Memory& memory, uint64_t base) {
    m_dmi_account = &memory;
    m_dmi_account_base = base;
  }
  /// Another accelerator instead of trav_out's GrUG unit.
  void set_accelerator(AccelPort* accel) { m_cluster->set_accelerator(accel); }
  GrugAccel* grug() { return m_grug.get(); }
  SimtCluster& cluster() { return *m_cluster; }
  /// Records, per core ("simt" / "core3"), one complete event per kernel launch (from the
  /// launch to the core's last result, named by the kernel) and, timed, one "stall" event per
  /// idle gap of the core's issue port of at least `stall_cycles` cycles; nullptr: off.
  void set_trace(vp::Trace* trace, uint64_t stall_cycles);

  /// Registers and cluster to their reset state (a running kernel is abandoned).
  void reset();
};

} // namespace simt
