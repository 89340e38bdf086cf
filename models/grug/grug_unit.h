#pragma once

// The GrUG unit as a TLM device (paper section IV.A, Fig. 4): memory-mapped registers, the
// projection (2 cycles) and hash (5 cycles) pipeline with `lanes` rays per cycle, and the
// hash-table cache whose misses fetch lines from global memory over the bus.
//
// Timing of one request issued at cycle A: its active lanes enter the pipeline `lanes` per
// cycle (beats at A, A+1, ...; a beat waits for a free issue slot if other requests hold the
// pipeline), each beat looks up the cache 2 + 5 cycles after it enters and its results are
// ready hit_latency cycles later. Blocking cache (mshrs = 0, the paper's): a miss fetches the
// line over `out` and stalls the pipeline until the line is back; later beats issue after the
// stall. Non-blocking (mshrs > 0): a miss holds one MSHR until its line is back, only that lane
// waits, a miss to a line already in flight merges, and the pipeline stalls only when every
// MSHR is busy.
//
// Instances (grug.instances): `per_core` (the default, the paper's reading: a "stand-alone
// processing block inside of a processor", Table II's 64 KB cache per processor core) gives each
// issuing core (TravRequest::source) its own pipeline and cache of the same geometry, created on
// that core's first request, so the unit need not know the core count; `shared` is one pipeline
// and one hash-table cache that every core's requests go through. Either way it is one device: one
// register block (enable, configuration, invalidate and soft reset apply to every instance,
// STATUS.BUSY is set while any instance is busy), performance counters and stats summed over the
// instances, and every instance's line fetches go through the one `out` socket, where they compete
// with each other.
//
// Loosely timed: requests are computed when they arrive, in host order, against a reservation
// timeline of pipeline slots, so requests from several cores (bind any number of
// sc_port<TravIf> to `trav_in`) interleave at their issue cycles. One approximation: a stall
// delays the beats issued after the missing one, not beats of requests that were already
// answered (they would have been frozen too in hardware).

#include "models/grug/trav_if.h"
#include "models/grug_core/grug_hash.h"
#include "models/grug_core/hash_cache.h"

#include "tlm/config.h"
#include "tlm/device.h"
#include "tlm/initiator.h"
#include "tlm/register_bank.h"
#include "tlm/reservation.h"
#include "tlm/stats.h"
#include "tlm/trace.h"

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>

#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

namespace grug {

/// How the cores' requests map onto pipelines (grug.instances).
enum class GrugInstances {
  SHARED,  ///< one pipeline and cache for every core (a study option)
  PER_CORE ///< one pipeline and cache per issuing core, created on its first request (default)
};

/// Parses "shared" / "per_core"; throws std::invalid_argument naming the value otherwise.
GrugInstances parse_instances(const std::string& text);
const char* to_string(GrugInstances instances);

/// Most distinct sources (cores) a per_core unit serves; a request from a higher one is refused.
constexpr uint32_t GRUG_MAX_INSTANCES = 1024;

struct GrugUnitParams {
  uint32_t lanes = 8;            ///< rays entering the pipeline per cycle (vector width)
  uint32_t hit_latency = 1;      ///< cycles from cache lookup to result on a hit
  uint32_t mshrs = 0;            ///< 0: blocking cache (paper); else outstanding misses
  uint32_t register_latency = 1; ///< cycles per MMIO register access
  GrugInstances instances = GrugInstances::PER_CORE;
  HashCacheConfig cache;
  sc_core::sc_time cycle = sc_core::sc_time(1, sc_core::SC_NS);

  /// Declares and reads the grug.* keys (grug.lanes, grug.cache.size, ...); `cycle` is the
  /// platform clock. Throws vp::ConfigError naming the key on an out-of-range value.
  static GrugUnitParams from_config(vp::Config& config, const sc_core::sc_time& cycle);
};

class GrugUnit : public vp::Device, public TravIf {
private:
  /// One projection/hash pipeline with its hash-table cache and miss state.
  struct Pipeline {
    HashCache cache;
    vp::ReservationTimeline issue;                   ///< pipeline entry slots, one per beat
    std::unordered_map<uint64_t, uint64_t> inflight; ///< line address -> cycle it is back
    std::vector<uint64_t> mshr_free;                 ///< per MSHR: cycle it is free again
    uint64_t busy_until = 0;                         ///< cycle the last result is ready
    vp::InitiatorTag tag; ///< its line fetches' initiator ("grug.pipeline3")
    std::string name;     ///< "pipeline3"
    /// Trace tracks (made on the first traced request): the beats, and the line fetches (one
    /// per MSHR, or one for a blocking cache).
    bool traced = false;
    uint32_t beat_track = 0;
    std::vector<uint32_t> fetch_tracks;

    Pipeline(const GrugUnitParams& params, std::string initiator);
    void idle(); ///< cache invalid, no miss in flight, nothing issued
  };
  /// The table registers a request reads (CONFIG, HASH_TABLE_BASE, GROUP_TABLE_BASE).
  struct TableConfig {
    GridSize grid;
    uint32_t entry_bytes;
    CellOrder order;
    uint64_t hash_base;
    uint64_t group_base;
  };
  /// One request's counts, added to the stats, PERF and ERROR once (account_request()).
  struct TravTally {
    uint64_t rays = 0, hits = 0, misses = 0, merged = 0, stalls = 0;
    uint64_t range_lanes = 0, nan_inf_lanes = 0, bus_errors = 0;
  };
  /// A lane's hash-table line: its bytes (none after a bus error) and when its entry is ready.
  struct LineAccess {
    const uint8_t* bytes;
    uint64_t line_address;
    uint64_t ready;
    bool bus_error;
  };

  GrugUnitParams m_params;
  std::vector<std::unique_ptr<Pipeline>> m_pipelines; ///< [per_core ? source : 0], null: unused
  size_t m_instance_count = 0;
  std::vector<uint8_t> m_line; ///< fetch buffer
  bool m_warned_disabled = false;
  vp::Trace* m_trace = nullptr;
  uint64_t m_cycle_ps = 1000;

  vp::Counter* m_stat_requests;
  vp::Counter* m_stat_rays;
  vp::Counter* m_stat_hits;
  vp::Counter* m_stat_misses;
  vp::Counter* m_stat_merged;
  vp::Counter* m_stat_stall_cycles;
  vp::Counter* m_stat_errors;
  vp::Counter* m_stat_bus_errors;
  vp::Histogram* m_stat_latency;

  // Register handlers.
  void write_ctrl(uint32_t old_value, uint32_t new_value);
  void write_locked_config(vp::Register& reg, uint32_t old_value);
  void write_irq_state(uint32_t old_value, uint32_t new_value);
  uint32_t read_status();
  void write_cache_ctrl(uint32_t old_value, uint32_t new_value);
  void write_perf_ctrl(uint32_t old_value, uint32_t new_value);

  bool enabled() const;
  /// Why the configuration is invalid, or nullptr.
  const char* config_problem() const;
  void soft_reset();
  void reset_state(); ///< reset() without driving the interrupt line
  /// The pipeline serving `source` (pipeline_index below GRUG_MAX_INSTANCES), created on first
  /// use.
  Pipeline& pipeline_for(uint32_t source);
  size_t pipeline_index(uint32_t source) const;
  /// Sets ERROR bits, counts `events` in PERF_ERRORS and the stats, updates the interrupt.
  void raise_error(uint32_t error_mask, uint64_t events);
  void update_irq();
  void add_perf(size_t index, uint64_t n);
  void clear_perf();

  uint64_t now_cycle() const;
  uint64_t to_cycle(const sc_core::sc_time& t) const; ///< rounded up
  /// Fetches the line at `line_address` starting at `cycle`; returns the cycle it is back, or
  /// sets `bus_error` (the line is then not filled).
  uint64_t fetch_line(Pipeline& pipe, uint64_t line_address, uint64_t cycle, bool& bus_error);
  /// Makes `pipe`'s trace tracks on its first traced event.
  void trace_tracks(Pipeline& pipe);

  // grug.trav, in the order a request goes through them.
  /// Throws std::invalid_argument on a malformed request.
  void check_request(const TravRequest& request) const;
  /// A disabled unit's answer: no group for every active lane, one cycle after `arrival`.
  void answer_disabled(const TravRequest& request, TravResponse& response, uint64_t arrival,
                       sc_core::sc_time& delay);
  /// Forgets `pipe`'s issue slots before `now` and, past 4096 entries, its landed lines.
  void prune(Pipeline& pipe, uint64_t now);
  TableConfig table_config() const;
  /// Issues one beat, the next `lanes` active lanes from `lane` (advanced past them), at
  /// `earliest` or the next free slot; returns its issue cycle, raises `done` to its results.
  uint64_t trav_beat(Pipeline& pipe, const TravRequest& request, const TableConfig& table,
                     uint64_t earliest, uint32_t& lane, TravResponse& response, TravTally& tally,
                     uint64_t& done);
  /// One lane looked up at cycle `at`: projection, hash, hash-table entry, group address.
  /// Returns the cycle its result is ready.
  uint64_t trav_lane(Pipeline& pipe, const TravRequest& request, uint32_t lane,
                     const TableConfig& table, uint64_t at, TravResponse& response,
                     TravTally& tally, uint64_t& beat_stall);
  /// The cache lookup of `address` at `at`: a hit, a hit on a line still in flight (merged),
  /// or a miss fetched (fetch_miss) and filled.
  LineAccess access_line(Pipeline& pipe, uint64_t address, uint64_t at, TravTally& tally,
                         uint64_t& beat_stall);
  /// A miss's fetch from `at`: waits for the first free MSHR, or stalls the beat for the whole
  /// fetch with a blocking cache; returns the cycle the line is back.
  uint64_t fetch_miss(Pipeline& pipe, uint64_t line_address, uint64_t at, TravTally& tally,
                      uint64_t& beat_stall, bool& bus_error);
  void account_request(const TravTally& tally);

public:
  tlm_utils::simple_initiator_socket<GrugUnit> out; ///< hash-table line fetches
  sc_core::sc_export<TravIf> trav_in;               ///< warp-wide requests from the cores
  sc_core::sc_out<bool> irq;                        ///< high while (ERROR & INT_ENABLE) != 0

  /// Throws std::invalid_argument naming the unit and the parameter on a bad one. Stats go
  /// under `stats_parent` as a child named like the module, else into an own root group.
  GrugUnit(const sc_core::sc_module_name& name, const GrugUnitParams& params,
           vp::StatGroup* stats_parent = nullptr);

  /// With per_core, `request.source` picks the instance; a source at or above
  /// GRUG_MAX_INSTANCES is refused like a malformed request (std::invalid_argument).
  void trav(const TravRequest& request, TravResponse& response, sc_core::sc_time& delay) override;

  const GrugUnitParams& params() const { return m_params; }
  /// The hash-table cache of the instance serving `source` (with `shared`, the one cache).
  /// Throws std::out_of_range when a per_core instance for `source` has not been created yet.
  const HashCache& cache(uint32_t source = 0) const;
  /// Instances created so far: 1 with `shared`, the distinct sources seen with `per_core`.
  size_t instances() const { return m_instance_count; }

  /// Records, per pipeline ("grug" / "pipeline3"), one complete event per beat (its issue
  /// cycle and stall; named "hit", or "miss" when a lane of it missed, with its lanes, hits,
  /// misses and stall cycles) and, on "pipeline3 fetch" (or "pipeline3 mshr1"), one per line
  /// fetch; nullptr turns it off.
  void set_trace(vp::Trace* trace) { m_trace = trace; }

  /// Power-on state: registers to reset values, cache invalid, pipeline idle, stats kept.
  void reset();
};

} // namespace grug
