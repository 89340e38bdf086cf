#include "tlm/trace.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

namespace vp {

namespace {

/// Traces still open at exit are closed by an atexit handler, so the file stays valid JSON
/// when the simulation ends through exit() without unwinding.
std::vector<Trace*>& open_traces() {
  static std::vector<Trace*> traces;
  return traces;
}

void close_open_traces() {
  auto traces = open_traces(); // close() edits the registry
  for (Trace* t : traces)
    t->close();
}

std::string json_string(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  out += '"';
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20) {
      out += fmt::format("\\u{:04x}", u);
    } else {
      out += c;
    }
  }
  out += '"';
  return out;
}

/// Picoseconds as a decimal count of microseconds (the unit of "ts" and "dur"), exact.
std::string micros(uint64_t ps) {
  return fmt::format("{}.{:06}", ps / 1000000, ps % 1000000);
}

} // namespace

Trace::Trace(const std::string& path) : m_path(path) {
  m_file = std::fopen(path.c_str(), "w");
  if (!m_file)
    throw std::runtime_error(fmt::format("trace: cannot open '{}' for writing", path));
  std::fputs("{\"displayTimeUnit\":\"ns\",\"traceEvents\":[", m_file);
  static const bool registered = [] {
    open_traces(); // constructed first, so destroyed after the handler has run
    std::atexit(close_open_traces);
    return true;
  }();
  (void)registered;
  open_traces().push_back(this);
}

Trace::~Trace() {
  close();
}

void Trace::close() {
  if (!m_file)
    return;
  std::fputs("\n]}\n", m_file);
  std::fclose(m_file);
  m_file = nullptr;
  auto& traces = open_traces();
  traces.erase(std::remove(traces.begin(), traces.end(), this), traces.end());
}

void Trace::begin_event() {
  std::fputs(m_events == 0 ? "\n" : ",\n", m_file);
  ++m_events;
}

uint32_t Trace::track(const std::string& process, const std::string& thread) {
  for (size_t i = 0; i < m_threads.size(); ++i)
    if (m_threads[i].first == process && m_threads[i].second == thread)
      return static_cast<uint32_t>(i);
  auto p = std::find(m_processes.begin(), m_processes.end(), process);
  uint32_t pid = static_cast<uint32_t>(p - m_processes.begin()) + 1;
  if (p == m_processes.end()) {
    m_processes.push_back(process);
    m_threads_per_process.push_back(0);
    if (m_file) {
      begin_event();
      fmt::print(m_file,
                 "{{\"name\":\"process_name\",\"ph\":\"M\",\"pid\":{},\"args\":{{\"name\":{}}}}}",
                 pid, json_string(process));
    }
  }
  const uint32_t tid = ++m_threads_per_process[pid - 1];
  if (m_file) {
    begin_event();
    fmt::print(
        m_file,
        "{{\"name\":\"thread_name\",\"ph\":\"M\",\"pid\":{},\"tid\":{},\"args\":{{\"name\":{}}}}}",
        pid, tid, json_string(thread));
    begin_event();
    fmt::print(m_file,
               "{{\"name\":\"thread_sort_index\",\"ph\":\"M\",\"pid\":{},\"tid\":{},\"args\":{{"
               "\"sort_index\":{}}}}}",
               pid, tid, tid);
  }
  m_threads.emplace_back(process, thread);
  m_tracks.push_back({pid, tid});
  return static_cast<uint32_t>(m_tracks.size() - 1);
}

void Trace::complete(uint32_t track, std::string_view name, uint64_t start_ps, uint64_t duration_ps,
                     uint64_t address, uint64_t bytes) {
  if (!m_file || track >= m_tracks.size())
    return;
  begin_event();
  const Track& t = m_tracks[track];
  fmt::print(m_file,
             "{{\"name\":{},\"ph\":\"X\",\"pid\":{},\"tid\":{},\"ts\":{},\"dur\":{},"
             "\"args\":{{\"addr\":\"0x{:x}\",\"bytes\":{}}}}}",
             json_string(name), t.pid, t.tid, micros(start_ps), micros(duration_ps), address,
             bytes);
}

} // namespace vp
