#pragma once
/// Transaction trace in the Chrome/Perfetto JSON trace-event format ({"traceEvents":[...]}),
/// streamed to a file as events happen; gzip-compressed when the path ends in ".gz" (Perfetto
/// opens both). One track per (process, thread) name pair, named by "M" metadata events (e.g.
/// process "bus", thread "simt.core3"; process "memory", thread "module3"). Events on one track
/// must not overlap (the JSON format wants "X" events on a thread nested): each source keeps
/// its events on a track of its own per resource. A Filter drops events outside a cycle window,
/// of other initiators or outside address ranges before they are formatted.
/// The file is valid JSON once close() runs: on destruction, or at process exit if still open.

#include "tlm/initiator.h"

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace vp {

class Trace {
public:
  /// Which events are written (docs/trace.md); the default keeps every event.
  struct Filter {
    uint64_t start_ps = 0;           ///< events that start before it are dropped
    uint64_t stop_ps = ~uint64_t{0}; ///< events that start at or after it are dropped
    /// Initiator names or dotted prefixes ("grug" keeps grug.pipeline3, "simt.core1" only
    /// simt.core1); empty: every initiator.
    std::vector<std::string> initiators;
    /// Half-open bus address ranges [first, second); an event with an address is kept when its
    /// bytes overlap one. Events without an address are not affected. Empty: every address.
    std::vector<std::pair<uint64_t, uint64_t>> ranges;
  };

  /// Opens (truncates) `path`; throws std::runtime_error naming the file if it cannot.
  explicit Trace(const std::string& path);
  Trace(const std::string& path, Filter filter);
  ~Trace();
  Trace(const Trace&) = delete;
  Trace& operator=(const Trace&) = delete;

  /// The track for (process, thread), created (with its metadata events) on first use.
  uint32_t track(const std::string& process, const std::string& thread);

  /// Whether an event starting at `start_ps` (simulated picoseconds) from `initiator` (nullptr:
  /// none named) passes the time and initiator filters; sources call it before they format
  /// arguments. Address ranges are checked by complete().
  bool wants(uint64_t start_ps, const InitiatorTag* initiator) {
    if (start_ps < m_filter.start_ps || start_ps >= m_filter.stop_ps)
      return false;
    return !initiator || m_filter.initiators.empty() || initiator_selected(*initiator);
  }
  /// Whether [address, address + bytes) passes the address ranges.
  bool wants_address(uint64_t address, uint64_t bytes) const;

  /// A complete ("X") event of a transaction on `track`; times in picoseconds of simulated
  /// time. Arguments: addr, bytes and, when given, the initiator's name. Filtered.
  void complete(uint32_t track, std::string_view name, uint64_t start_ps, uint64_t duration_ps,
                uint64_t address, uint64_t bytes, const InitiatorTag* initiator = nullptr);
  /// A complete event with arguments `args`: the members of a JSON object, without braces
  /// ("\"lanes\":8,\"hits\":7", or empty). Filtered by time and initiator only.
  void slice(uint32_t track, std::string_view name, uint64_t start_ps, uint64_t duration_ps,
             const InitiatorTag* initiator, std::string_view args);

  /// Ends the JSON document and closes the file; later events are dropped. Idempotent.
  void close();

  const std::string& path() const { return m_path; }
  bool compressed() const { return m_gz != nullptr; }
  /// Events written, the tracks' metadata included.
  uint64_t events() const { return m_events; }
  const Filter& filter() const { return m_filter; }

  /// The JSON string literal of `s` (quoted, escaped).
  static std::string json_string(std::string_view s);

private:
  struct Track {
    uint32_t pid;
    uint32_t tid;
  };

  bool initiator_selected(const InitiatorTag& tag);
  void begin_event();
  /// begin_event() and a complete ("X") event's fields up to its open "args" object.
  void begin_complete(uint32_t track, std::string_view name, uint64_t start_ps,
                      uint64_t duration_ps);
  void flush_buffer();

  std::string m_path;
  Filter m_filter;
  std::FILE* m_file = nullptr;
  void* m_gz = nullptr;                                       // gzFile when compressed
  std::string m_buffer;                                       // formatted events not yet written
  std::vector<std::string> m_processes;                       // index = pid - 1
  std::vector<std::pair<std::string, std::string>> m_threads; // (process, thread), index = track
  std::vector<Track> m_tracks;
  std::vector<uint32_t> m_threads_per_process;
  std::vector<int8_t> m_initiator_selected; // by InitiatorTag::key(): -1 unknown, 0 no, 1 yes
  uint64_t m_events = 0;
};

} // namespace vp
