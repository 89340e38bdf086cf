#pragma once
/// Global memory: a sparse paged store behind M interleaved modules, each with its own
/// bandwidth and latency: fixed, or a DRAM channel of banks with row buffers
/// (Params::timing). Addresses are offsets within the memory (the router translates). Timed
/// mode: each module reserves its beats on a ReservationTimeline; an unloaded single-beat
/// access takes L cycles. Functional mode: no delay, DMI one page at a time. Traffic is
/// counted per initiator (InitiatorTag). The timing model and its accuracy: docs/timing.md.

#include "tlm/config.h"
#include "tlm/cycle_clock.h"
#include "tlm/divider.h"
#include "tlm/initiator.h"
#include "tlm/reservation.h"
#include "tlm/stats.h"

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_target_socket.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vp {

class Trace;

class Memory : public sc_core::sc_module {
public:
  /// Backing pages: allocated on first write (or DMI grant); untouched pages read as zero.
  static constexpr unsigned PAGE_BITS = 16;
  static constexpr uint64_t PAGE_SIZE = uint64_t{1} << PAGE_BITS;

  enum class Timing { FIXED, DRAM };
  enum class PagePolicy { OPEN, CLOSED };
  /// DRAM timing of every module (Timing::DRAM).
  struct Dram {
    uint32_t banks = 8;        ///< banks per module
    uint64_t row_bytes = 2048; ///< bytes of a row (per bank; a power of two)
    uint32_t trcd_cycles = 14; ///< activate: row open to first column access
    uint32_t trp_cycles = 14;  ///< precharge: row closed
    PagePolicy page_policy = PagePolicy::OPEN;
  };

  struct Params {
    uint64_t size = uint64_t{1} << 32; ///< bytes of address space
    uint32_t modules = 8;              ///< M
    uint64_t interleave_bytes = 64;    ///< chunk size, a power of two
    uint32_t bytes_per_cycle = 8;      ///< B, per module
    uint32_t latency_cycles = 100;     ///< L >= 1: unloaded single-beat access
    sc_core::sc_time cycle = sc_core::sc_time(1, sc_core::SC_NS);
    bool timed = true;           ///< false: functional (no delay, DMI)
    size_t max_intervals = 4096; ///< per-module timeline cap (docs/timing.md)
    Timing timing = Timing::FIXED;
    Dram dram;
  };

private:
  struct Region {
    std::string name;
    uint64_t base;
    uint64_t end; // one past the last byte
    Counter* bytes_read;
    Counter* bytes_written;
  };
  struct ByteCounters {
    Counter* read;
    Counter* written;
  };
  struct ModuleStats {
    Counter* accesses;
    Counter* bytes_read;
    Counter* bytes_written;
    Histogram* queue_cycles;
    Counter* row_hits = nullptr; // DRAM timing only
    Counter* row_misses = nullptr;
    Counter* row_conflicts = nullptr;
  };
  struct InitiatorStats {
    Counter* requests;
    Counter* bytes_read;
    Counter* bytes_written;
    Histogram* queue_cycles;
  };
  /// One DRAM bank: its activations and precharges, and the row it holds open.
  struct Bank {
    static constexpr uint64_t NO_ROW = ~uint64_t{0};
    ReservationTimeline timeline;
    uint64_t open_row = NO_ROW;
    uint64_t ready = 0; // cycle the last activation completes
  };

  void b_transport(tlm::tlm_generic_payload& tx, sc_core::sc_time& delay);
  unsigned int transport_dbg(tlm::tlm_generic_payload& tx);
  bool get_direct_mem_ptr(tlm::tlm_generic_payload& tx, tlm::tlm_dmi& dmi);

  /// The writable page (allocated, or copied from its shared bytes, on first use).
  uint8_t* page_for_write(uint64_t page);
  /// The page's bytes (its own, else shared ones), or nullptr for an untouched page (zeros).
  const uint8_t* page_for_read(uint64_t page) const;
  void copy_in(uint64_t addr, const uint8_t* src, uint64_t size);
  void copy_out(uint64_t addr, uint8_t* dst, uint64_t size) const;
  void masked_access(tlm::tlm_generic_payload& tx);
  /// The module of interleave chunk `chunk` (no division for a power-of-two module count).
  size_t chunk_module(uint64_t chunk) const {
    return static_cast<size_t>(m_module_mask ? chunk & m_module_mask : chunk % m_params.modules);
  }
  /// Completion cycle of an access of `size` bytes at `addr` that may start at `start`
  /// (m_clock: the current simulation cycle).
  uint64_t schedule(uint64_t addr, uint64_t size, uint64_t start, bool is_write);
  /// Reserves the beats of `bytes` from `addr` (its first byte in module `m`) on module `m`;
  /// returns the cycle its part completes.
  uint64_t reserve_module(size_t m, uint64_t addr, uint64_t bytes, uint64_t start, bool is_write);
  /// DRAM timing: the cycle module `m`'s bank for `addr` (set in `bank`) can deliver data for
  /// a request at `start` (after activating the row; precharging another first), with the row
  /// statistics.
  uint64_t open_row(size_t m, uint64_t addr, uint64_t start, Bank*& bank);
  /// The stats of the initiator a tag names (made when first seen).
  InitiatorStats& initiator_stats(const InitiatorTag& tag) {
    const uint32_t k = tag.key();
    if (__builtin_expect(k < m_initiator_stats.size() && m_initiator_stats[k] != nullptr, 1))
      return *m_initiator_stats[k];
    return new_initiator_stats(tag);
  }
  [[gnu::noinline]] InitiatorStats& new_initiator_stats(const InitiatorTag& tag);
  /// Cycles since the start of simulation, or to the last completion if that is later.
  uint64_t elapsed_cycles() const;
  /// Adds `size` >= 1 bytes at `addr` to the region byte counts (one lookup within a page).
  void count_region_bytes(uint64_t addr, uint64_t size, bool is_write);
  void count_region_bytes_by_search(uint64_t addr, uint64_t size, bool is_write);
  /// Rebuilds m_page_label after the labels changed.
  void index_regions();
  [[gnu::cold, gnu::noinline]] bool reject(tlm::tlm_generic_payload& tx,
                                           tlm::tlm_response_status status, const char* why);

  Params m_params;
  CycleClock m_clock;
  Divider m_per_beat; // by bytes_per_cycle
  uint64_t m_cycle_ps = 1;
  uint64_t m_last_done = 0; // latest completion cycle so far
  bool m_dmi_granted = false;
  unsigned m_interleave_bits;
  uint64_t m_module_mask = 0; // modules - 1 when modules is a power of two above 1, else 0
  std::vector<std::unique_ptr<uint8_t[]>> m_pages;
  size_t m_pages_allocated = 0;
  std::vector<const uint8_t*> m_shared; // per page without its own: a loader's bytes, or null
  size_t m_pages_shared = 0;
  std::vector<std::shared_ptr<const void>> m_owners; // keep the shared bytes alive
  std::vector<ReservationTimeline> m_timelines;
  std::vector<uint64_t> m_module_bytes; // scratch for multi-chunk accesses
  std::vector<uint64_t> m_module_addr;  // scratch: the first address of each module's part
  uint64_t m_queue_scratch = 0;         // the longest wait of the access being scheduled
  std::vector<Bank> m_banks;            // DRAM timing: module m's banks at [m * banks, ...)
  unsigned m_row_bits = 0;
  std::vector<std::unique_ptr<InitiatorStats>> m_initiator_stats; // by InitiatorTag::key()
  StatGroup* m_initiators_group = nullptr;
  std::vector<Region> m_regions; // sorted by base, disjoint
  size_t m_last_region = 0;
  std::vector<ByteCounters> m_byte_counters; // [0] unlabelled, [k + 1] m_regions[k]
  std::vector<uint16_t> m_page_label;        // per page: 1 + its m_byte_counters index, 0: search
  std::unique_ptr<StatGroup> m_stats;
  std::vector<ModuleStats> m_module_stats;
  StatGroup* m_region_stats = nullptr;
  Counter* m_reads = nullptr;
  Counter* m_writes = nullptr;
  Counter* m_unlabelled_read = nullptr;
  Counter* m_unlabelled_written = nullptr;
  Counter* m_errors = nullptr;
  Trace* m_trace = nullptr;
  std::vector<uint32_t> m_tracks;
  uint64_t m_trace_base = 0;                 // bus address of offset 0, for the trace
  const InitiatorTag* m_trace_tag = nullptr; // the initiator of the access being scheduled

public:
  tlm_utils::simple_target_socket<Memory> in;

  /// Throws std::invalid_argument naming the memory and the bad parameter.
  /// Stats go under `parent` (as a child named like the module), else into an own root group.
  Memory(const sc_core::sc_module_name& name, const Params& params, StatGroup* parent = nullptr);
  ~Memory() override;

  /// Params from config keys `<prefix>.size_bytes`, `.modules`, `.interleave_bytes`,
  /// `.bytes_per_cycle`, `.latency_cycles`, `.max_intervals`, `.timing` and `.dram.*`; a bad
  /// value is a ConfigError.
  static Params params_from(Config& cfg, const std::string& prefix, const sc_core::sc_time& cycle);
  /// As above; `defaults` gives the values of keys that are not set (e.g. a platform's size).
  static Params params_from(Config& cfg, const std::string& prefix, const sc_core::sc_time& cycle,
                            const Params& defaults);
  /// Why `params` are unusable ("" when they are fine).
  static std::string problem(const Params& params);

  /// Functional <-> timed; every DMI pointer handed out is invalidated on a change.
  void set_timed(bool timed);
  bool timed() const { return m_params.timed; }
  const Params& params() const { return m_params; }

  /// Names [base, base + size) for per-region byte stats; throws naming both regions on an
  /// overlap, or the region when it leaves the memory.
  void label_region(const std::string& name, uint64_t base, uint64_t size);

  /// Loader access: no timing, no stats; throws std::out_of_range naming the range.
  void write(uint64_t addr, const void* data, uint64_t size);
  /// As write(), without a copy: whole pages not yet written read `bytes` in place (kept
  /// alive by `owner`) until the first write or DMI grant copies them (copy on write), so a
  /// large read-only region (a 512 MiB hash table) is not held twice. The caller must not
  /// change the bytes while the memory lives.
  void share(uint64_t addr, uint64_t size, const uint8_t* bytes, std::shared_ptr<const void> owner);
  void read(uint64_t addr, void* data, uint64_t size) const;

  /// Traffic that bypassed b_transport (an initiator's DMI accesses, reported once per
  /// transaction it stands for): counts `bytes` at `addr` in the region byte stats and in
  /// moduleN.accesses / bytes_read / bytes_written, and in the initiator's bytes when `tag` is
  /// given, without timing. Out-of-range: ignored.
  void account(uint64_t addr, uint64_t bytes, bool is_read, const InitiatorTag* tag = nullptr);

  size_t pages_allocated() const { return m_pages_allocated; }
  const ReservationTimeline& timeline(size_t module) const { return m_timelines.at(module); }
  size_t module_of(uint64_t addr) const { return chunk_module(addr >> m_interleave_bits); }
  StatGroup& stats() { return *m_stats; }

  /// Records every module reservation on one track per module, with the bus address
  /// (`bus_base` + offset) and the initiator of its transaction; nullptr turns it off.
  void set_trace(Trace* trace, uint64_t bus_base = 0);

  /// Forgets reservations and zeroes the stats; contents and region labels stay.
  void reset();
};

} // namespace vp
