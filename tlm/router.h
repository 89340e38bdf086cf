#pragma once
/// TLM-2.0 interconnect with a named address map: one target socket per initiator
/// (initiator_socket("cpu0")), one initiator socket per mapped region, whose target sees the
/// offset within it. Timed mode: n bytes hold the bus (with `crossbar`, the target's port)
/// for ceil(n / width) beats on a ReservationTimeline and reach the target `latency` cycles
/// after the last beat. A transaction without an InitiatorTag carries its socket's for the
/// call; each tag is counted under its own group. Details: docs/timing.md.

#include "tlm/config.h"
#include "tlm/cycle_clock.h"
#include "tlm/divider.h"
#include "tlm/initiator.h"
#include "tlm/reservation.h"
#include "tlm/stats.h"

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vp {

class Trace;

class Router : public sc_core::sc_module {
public:
  using TargetSocket = tlm_utils::simple_target_socket_tagged<Router>;
  using InitiatorSocket = tlm_utils::simple_initiator_socket_tagged<Router>;
  /// Any TLM-2.0 base-protocol target socket (simple, passthrough, multi-passthrough).
  using TargetSocketBase =
      tlm::tlm_base_target_socket_b<32, tlm::tlm_fw_transport_if<>, tlm::tlm_bw_transport_if<>>;

  struct Params {
    uint32_t width_bytes = 64;   ///< bytes per beat cycle
    uint32_t latency_cycles = 2; ///< request to target, after the last beat (>= 1)
    sc_core::sc_time cycle = sc_core::sc_time(1, sc_core::SC_NS);
    bool crossbar = true;        ///< one timeline per target port, else one shared bus
    bool timed = true;           ///< false: forward without delay or contention
    size_t max_intervals = 4096; ///< per-timeline cap (docs/timing.md)
  };

  /// One mapped address range; the target sees `offset + (address - base)`.
  struct Region {
    std::string name;
    uint64_t base;
    uint64_t last; // inclusive, so a region may end at 2^64 - 1
    size_t port;
    uint64_t offset;
  };

private:
  struct InitiatorStats {
    Counter* requests;
    Counter* reads;
    Counter* writes;
    Counter* bytes;
    Counter* errors;
    Histogram* queue_cycles;
    Histogram* latency_cycles;
  };
  struct TagEntry {
    bool seen = false;
    std::unique_ptr<InitiatorStats> stats;
  };
  struct Port {
    std::unique_ptr<InitiatorSocket> socket;
    const TargetSocketBase* target; // nullptr when bound by the caller
  };

  void b_transport(int id, tlm::tlm_generic_payload& tx, sc_core::sc_time& delay);
  /// Answers a transaction to no region, or across a region's end, with an address error.
  [[gnu::cold, gnu::noinline]] void reject(int id, tlm::tlm_generic_payload& tx, const Region* r);
  unsigned int transport_dbg(int id, tlm::tlm_generic_payload& tx);
  bool get_direct_mem_ptr(int id, tlm::tlm_generic_payload& tx, tlm::tlm_dmi& dmi);
  void invalidate_direct_mem_ptr(int port, sc_dt::uint64 start, sc_dt::uint64 end);
  /// The region holding `addr`, or nullptr (the last hit, else O(log regions)).
  const Region* decode(uint64_t addr) const {
    if (m_last_region < m_regions.size()) {
      const Region& last = m_regions[m_last_region];
      if (addr >= last.base && addr <= last.last)
        return &last; // consecutive transactions mostly hit one region
    }
    return decode_search(addr);
  }
  const Region* decode_search(uint64_t addr) const;
  void check_elaborating(const char* what) const;
  /// The stats of initiator group `g` (a socket's or a tag's).
  static InitiatorStats make_stats(StatGroup& g);
  /// The stats of a tag (made when first seen); nullptr for a tag named like a socket.
  InitiatorStats* tag_stats(const InitiatorTag& tag);

  Params m_params;
  CycleClock m_clock;
  Divider m_per_beat; // by width_bytes
  uint64_t m_cycle_ps = 1;
  std::vector<Region> m_regions;    // sorted by base, disjoint
  mutable size_t m_last_region = 0; // decode()'s last hit (size(): none)
  std::vector<std::unique_ptr<TargetSocket>> m_initiators;
  std::vector<std::string> m_initiator_names;
  std::vector<InitiatorStats> m_initiator_stats;
  std::vector<std::unique_ptr<InitiatorTag>> m_socket_tags; // per initiator socket
  std::vector<TagEntry> m_tag_stats;                        // by InitiatorTag::key()
  std::vector<Port> m_ports;
  std::vector<ReservationTimeline> m_timelines; // [0] shared bus, or one per port
  std::unique_ptr<StatGroup> m_stats;
  Trace* m_trace = nullptr;
  std::vector<uint32_t> m_tracks; // by InitiatorTag::key(); NO_TRACK: not made yet
  static constexpr uint32_t NO_TRACK = ~uint32_t{0};
  /// The trace track of initiator `tag` (made on its first event).
  uint32_t trace_track(const InitiatorTag& tag);

public:
  /// Throws std::invalid_argument naming the router and the bad parameter. Stats go under
  /// `parent` (as a child named like the module), else into an own root group.
  Router(const sc_core::sc_module_name& name, const Params& params, StatGroup* parent = nullptr);
  ~Router() override;

  /// Params from config keys `<prefix>.width_bytes`, `.latency_cycles`, `.crossbar`,
  /// `.max_intervals`; a bad value is a ConfigError naming the prefix.
  static Params params_from(Config& cfg, const std::string& prefix, const sc_core::sc_time& cycle);
  /// Why `params` are unusable ("" when they are fine).
  static std::string problem(const Params& params);

  /// The target socket for initiator `name` (created on first call, during elaboration);
  /// bind the initiator's socket to it. `name` names its stats group (a dotted name nests:
  /// "traffic.dma" is `<router>.traffic.dma`) and trace track.
  TargetSocket& initiator_socket(const std::string& name);

  /// A new initiator socket `name` towards a target the caller binds; returns its port index.
  size_t add_target_port(const std::string& name);
  InitiatorSocket& target_port(size_t port) { return *m_ports.at(port).socket; }

  /// Maps [base, base + size) to `target` (bound here on first use; one port per target).
  /// Throws std::invalid_argument naming both regions and their ranges on an overlap.
  void map(const std::string& name, uint64_t base, uint64_t size, TargetSocketBase& target,
           uint64_t offset = 0);
  /// Maps [base, base + size) to a port made by add_target_port().
  void map(const std::string& name, uint64_t base, uint64_t size, size_t port, uint64_t offset = 0);

  const std::vector<Region>& regions() const { return m_regions; }
  const ReservationTimeline& timeline(size_t i = 0) const { return m_timelines.at(i); }
  StatGroup& stats() { return *m_stats; }
  void set_timed(bool timed) { m_params.timed = timed; }
  bool timed() const { return m_params.timed; }

  /// Records every bus grant on one track per initiator (a tagged transaction's tag, else its
  /// socket), named by the initiator; nullptr turns it off.
  void set_trace(Trace* trace);

  /// Forgets reservations and zeroes the stats; the map stays.
  void reset();
};

} // namespace vp
