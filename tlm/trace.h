#pragma once
/// Transaction trace in the Chrome/Perfetto JSON trace-event format ({"traceEvents":[...]}),
/// streamed to a file as events happen. One track per (process, thread) name pair, named by
/// "M" metadata events (e.g. process "bus", thread "cpu0"; process "memory", thread "module3").
/// The file is valid JSON once close() runs: on destruction, or at process exit if still open.

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace vp {

class Trace {
public:
  /// Opens (truncates) `path`; throws std::runtime_error naming the file if it cannot.
  explicit Trace(const std::string& path);
  ~Trace();
  Trace(const Trace&) = delete;
  Trace& operator=(const Trace&) = delete;

  /// The track for (process, thread), created (with its metadata events) on first use.
  uint32_t track(const std::string& process, const std::string& thread);

  /// A complete ("X") event on `track`; times in picoseconds of simulated time.
  void complete(uint32_t track, std::string_view name, uint64_t start_ps, uint64_t duration_ps,
                uint64_t address, uint64_t bytes);

  /// Ends the JSON document and closes the file; later events are dropped. Idempotent.
  void close();

  const std::string& path() const { return m_path; }
  uint64_t events() const { return m_events; }

private:
  struct Track {
    uint32_t pid;
    uint32_t tid;
  };

  void begin_event();

  std::string m_path;
  std::FILE* m_file = nullptr;
  std::vector<std::string> m_processes;                       // index = pid - 1
  std::vector<std::pair<std::string, std::string>> m_threads; // (process, thread), index = track
  std::vector<Track> m_tracks;
  std::vector<uint32_t> m_threads_per_process;
  uint64_t m_events = 0;
};

} // namespace vp
