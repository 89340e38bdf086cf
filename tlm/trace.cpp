#include "tlm/trace.h"

#include <fmt/format.h>
#include <zlib.h>

#include <algorithm>
#include <cstdlib>
#include <iterator>
#include <stdexcept>

namespace vp {

namespace {

/// Bytes of formatted events kept before one write (or one gzip call).
constexpr size_t BUFFER_BYTES = size_t{1} << 20;

/// Traces still open at exit are closed by an atexit handler, so the file stays valid JSON
/// (and a complete gzip stream) when the simulation ends through exit() without unwinding.
std::vector<Trace*>& open_traces() {
  static std::vector<Trace*> traces;
  return traces;
}

void close_open_traces() {
  auto traces = open_traces(); // close() edits the registry
  for (Trace* t : traces)
    t->close();
}

bool ends_with(const std::string& s, std::string_view tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

/// Appends the JSON string literal of `s` to `out` (no allocation for plain text).
void append_json_string(std::string& out, std::string_view s) {
  out += '"';
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20) {
      fmt::format_to(std::back_inserter(out), "\\u{:04x}", u);
    } else {
      out += c;
    }
  }
  out += '"';
}

} // namespace

std::string Trace::json_string(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  append_json_string(out, s);
  return out;
}

Trace::Trace(const std::string& path) : Trace(path, Filter()) {}

Trace::Trace(const std::string& path, Filter filter) : m_path(path), m_filter(std::move(filter)) {
  if (ends_with(path, ".gz")) {
    // Level 1: a trace compresses about tenfold even so, at a fraction of level 6's time.
    gzFile gz = gzopen(path.c_str(), "wb1");
    if (!gz)
      throw std::runtime_error(fmt::format("trace: cannot open '{}' for writing", path));
    m_gz = gz;
  } else {
    m_file = std::fopen(path.c_str(), "wb");
    if (!m_file)
      throw std::runtime_error(fmt::format("trace: cannot open '{}' for writing", path));
  }
  m_buffer.reserve(BUFFER_BYTES + 4096);
  m_buffer += "{\"displayTimeUnit\":\"ns\",\"traceEvents\":[";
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

void Trace::flush_buffer() {
  if (m_buffer.empty())
    return;
  if (m_gz)
    gzwrite(static_cast<gzFile>(m_gz), m_buffer.data(), static_cast<unsigned>(m_buffer.size()));
  else if (m_file)
    std::fwrite(m_buffer.data(), 1, m_buffer.size(), m_file);
  m_buffer.clear();
}

void Trace::close() {
  if (!m_file && !m_gz)
    return;
  m_buffer += "\n]}\n";
  flush_buffer();
  if (m_gz)
    gzclose(static_cast<gzFile>(m_gz));
  else
    std::fclose(m_file);
  m_file = nullptr;
  m_gz = nullptr;
  auto& traces = open_traces();
  traces.erase(std::remove(traces.begin(), traces.end(), this), traces.end());
}

void Trace::begin_event() {
  if (m_buffer.size() >= BUFFER_BYTES)
    flush_buffer();
  m_buffer += m_events == 0 ? "\n" : ",\n";
  ++m_events;
}

bool Trace::initiator_selected(const InitiatorTag& tag) {
  if (tag.key() >= m_initiator_selected.size())
    m_initiator_selected.resize(tag.key() + 1, -1);
  int8_t& known = m_initiator_selected[tag.key()];
  if (known < 0) {
    const std::string& name = tag.name();
    known = 0;
    for (const std::string& p : m_filter.initiators)
      if (name == p ||
          (name.size() > p.size() && name.compare(0, p.size(), p) == 0 && name[p.size()] == '.'))
        known = 1;
  }
  return known > 0;
}

bool Trace::wants_address(uint64_t address, uint64_t bytes) const {
  if (m_filter.ranges.empty())
    return true;
  const uint64_t end = address + std::max<uint64_t>(bytes, 1);
  for (const auto& [first, last] : m_filter.ranges)
    if (address < last && first < end)
      return true;
  return false;
}

uint32_t Trace::track(const std::string& process, const std::string& thread) {
  for (size_t i = 0; i < m_threads.size(); ++i)
    if (m_threads[i].first == process && m_threads[i].second == thread)
      return static_cast<uint32_t>(i);
  const bool open = m_file || m_gz;
  auto p = std::find(m_processes.begin(), m_processes.end(), process);
  uint32_t pid = static_cast<uint32_t>(p - m_processes.begin()) + 1;
  if (p == m_processes.end()) {
    m_processes.push_back(process);
    m_threads_per_process.push_back(0);
    if (open) {
      begin_event();
      fmt::format_to(
          std::back_inserter(m_buffer),
          "{{\"name\":\"process_name\",\"ph\":\"M\",\"pid\":{},\"args\":{{\"name\":{}}}}}", pid,
          json_string(process));
    }
  }
  const uint32_t tid = ++m_threads_per_process[pid - 1];
  if (open) {
    begin_event();
    fmt::format_to(
        std::back_inserter(m_buffer),
        "{{\"name\":\"thread_name\",\"ph\":\"M\",\"pid\":{},\"tid\":{},\"args\":{{\"name\":{}}}}}",
        pid, tid, json_string(thread));
    begin_event();
    fmt::format_to(std::back_inserter(m_buffer),
                   "{{\"name\":\"thread_sort_index\",\"ph\":\"M\",\"pid\":{},\"tid\":{},\"args\":{{"
                   "\"sort_index\":{}}}}}",
                   pid, tid, tid);
  }
  m_threads.emplace_back(process, thread);
  m_tracks.push_back({pid, tid});
  return static_cast<uint32_t>(m_tracks.size() - 1);
}

void Trace::begin_complete(uint32_t track, std::string_view name, uint64_t start_ps,
                           uint64_t duration_ps) {
  begin_event();
  const Track& t = m_tracks[track];
  // "ts" and "dur" are microseconds: picoseconds as an exact decimal.
  m_buffer += "{\"name\":";
  append_json_string(m_buffer, name);
  fmt::format_to(std::back_inserter(m_buffer),
                 ",\"ph\":\"X\",\"pid\":{},\"tid\":{},\"ts\":{}.{:06},\"dur\":{}.{:06},\"args\":{{",
                 t.pid, t.tid, start_ps / 1000000, start_ps % 1000000, duration_ps / 1000000,
                 duration_ps % 1000000);
}

void Trace::complete(uint32_t track, std::string_view name, uint64_t start_ps, uint64_t duration_ps,
                     uint64_t address, uint64_t bytes, const InitiatorTag* initiator) {
  if ((!m_file && !m_gz) || track >= m_tracks.size() || !wants(start_ps, initiator) ||
      !wants_address(address, bytes))
    return;
  begin_complete(track, name, start_ps, duration_ps);
  fmt::format_to(std::back_inserter(m_buffer), "\"addr\":\"0x{:x}\",\"bytes\":{}", address, bytes);
  if (initiator) {
    m_buffer += ",\"initiator\":";
    append_json_string(m_buffer, initiator->name());
  }
  m_buffer += "}}";
}

void Trace::slice(uint32_t track, std::string_view name, uint64_t start_ps, uint64_t duration_ps,
                  const InitiatorTag* initiator, std::string_view args) {
  if ((!m_file && !m_gz) || track >= m_tracks.size() || !wants(start_ps, initiator))
    return;
  begin_complete(track, name, start_ps, duration_ps);
  m_buffer += args;
  m_buffer += "}}";
}

} // namespace vp
