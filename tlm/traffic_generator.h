#pragma once
/// A synthetic TLM-2.0 initiator for interference studies: it issues reads and writes over
/// an address window in a linear, random or strided pattern, at a fixed rate (open loop) or
/// with a fixed number of requests outstanding (closed loop), between a start and a stop
/// cycle, and counts what it got (requests, bytes, errors, latency, bandwidth).
///
/// Time: loosely timed with its own local offset, synchronising (wait) once the offset
/// reaches `quantum_cycles`, as a quantum keeper does; requests carry their issue time as the
/// b_transport delay, so the bus and memory see them at that cycle. Deterministic: the random
/// pattern and the read/write mix come from a generator seeded by `seed`.

#include "tlm/config.h"
#include "tlm/stats.h"

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vp {

class TrafficGenerator : public sc_core::sc_module {
public:
  enum class Pattern { LINEAR, RANDOM, STRIDED };

  struct Params {
    Pattern pattern = Pattern::LINEAR;
    uint64_t base = 0;            ///< first byte of the window (bus address)
    uint64_t size = 1 << 20;      ///< bytes of the window; the pattern wraps inside it
    uint32_t request_bytes = 64;  ///< bytes per request; addresses are aligned to it
    uint64_t stride_bytes = 4096; ///< strided: distance between consecutive requests
    double read_fraction = 1.0;   ///< share of reads (the rest are writes), 0..1
    uint64_t interval_cycles = 0; ///< open loop: one request every this many cycles
    uint32_t outstanding = 1;     ///< closed loop (interval 0): requests in flight
    uint64_t start_cycle = 0;     ///< first request at this cycle
    uint64_t stop_cycle = 0;      ///< no request at or after it; 0: never stop
    uint64_t max_requests = 0;    ///< stop after this many; 0: no limit
    uint64_t seed = 1;
    uint64_t quantum_cycles = 256;
    sc_core::sc_time cycle = sc_core::sc_time(1, sc_core::SC_NS);
  };

  /// Why `params` are unusable ("" when they are fine).
  static std::string problem(const Params& params);
  /// Declares and reads `<prefix>.pattern`, `.base`, `.size_bytes`, `.request_bytes`,
  /// `.stride_bytes`, `.read_fraction`, `.interval_cycles`, `.outstanding`, `.start_cycle`,
  /// `.stop_cycle`, `.max_requests`, `.seed`; `defaults` gives the values of keys not set. A
  /// bad value is a ConfigError naming the prefix.
  static Params params_from(Config& cfg, const std::string& prefix, const Params& defaults);

  tlm_utils::simple_initiator_socket<TrafficGenerator> out;

  /// Throws std::invalid_argument naming the generator and the bad parameter. Stats go under
  /// `parent` (as a child group at the dotted path `stats_name`), else into an own root group.
  TrafficGenerator(const sc_core::sc_module_name& name, const Params& params,
                   StatGroup* parent = nullptr, const std::string& stats_name = "");
  ~TrafficGenerator() override;

  const Params& params() const { return m_params; }
  StatGroup& stats() { return *m_stats; }
  /// Whether the last request has been answered (never, without a stop or a request limit).
  bool finished() const { return m_finished; }

private:
  void run();
  /// The address of request number `n`.
  uint64_t address(uint64_t n);
  uint64_t next_random();

  Params m_params;
  uint64_t m_rng;
  uint64_t m_slots; // request_bytes-sized slots in the window
  bool m_finished = false;
  std::vector<uint8_t> m_data;
  std::unique_ptr<StatGroup> m_own_stats;
  StatGroup* m_stats;
  Counter* m_requests;
  Counter* m_reads;
  Counter* m_writes;
  Counter* m_bytes;
  Counter* m_errors;
  Histogram* m_latency;
  uint64_t m_first_issue = 0;
  uint64_t m_last_done = 0;
};

} // namespace vp
