#include "tlm/traffic_generator.h"

#include "tlm/log.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vp {

namespace {
const char* pattern_name(TrafficGenerator::Pattern p) {
  switch (p) {
  case TrafficGenerator::Pattern::RANDOM:
    return "random";
  case TrafficGenerator::Pattern::STRIDED:
    return "strided";
  default:
    return "linear";
  }
}
} // namespace

std::string TrafficGenerator::problem(const Params& p) {
  if (p.request_bytes == 0 || p.request_bytes > 4096)
    return fmt::format("request_bytes {} is not in 1..4096", p.request_bytes);
  if (p.size < p.request_bytes)
    return fmt::format("size_bytes {} is smaller than one request ({} bytes)", p.size,
                       p.request_bytes);
  if (p.size - 1 > ~uint64_t{0} - p.base)
    return fmt::format("the window at {:#x} of {:#x} bytes wraps around the address space", p.base,
                       p.size);
  if (!(p.read_fraction >= 0.0 && p.read_fraction <= 1.0))
    return fmt::format("read_fraction {} is not in 0..1", p.read_fraction);
  if (p.pattern == Pattern::STRIDED && p.stride_bytes == 0)
    return "stride_bytes must be at least 1 for the strided pattern";
  if (p.interval_cycles == 0 && (p.outstanding == 0 || p.outstanding > 1024))
    return fmt::format("outstanding {} is not in 1..1024 (or set interval_cycles)", p.outstanding);
  if (p.stop_cycle != 0 && p.stop_cycle <= p.start_cycle)
    return fmt::format("stop_cycle {} is not after start_cycle {}", p.stop_cycle, p.start_cycle);
  if (p.quantum_cycles == 0)
    return "quantum_cycles must be at least 1";
  if (p.cycle.value() == 0)
    return "the cycle must be longer than the time resolution";
  return {};
}

TrafficGenerator::Params TrafficGenerator::params_from(Config& cfg, const std::string& prefix,
                                                       const Params& d) {
  Params p = d;
  p.pattern = [&] {
    const std::string v =
        cfg.get_enum(prefix + ".pattern", pattern_name(d.pattern), {"linear", "random", "strided"},
                     "address pattern: linear (consecutive requests), random "
                     "(uniform over the window) or strided (stride_bytes apart)");
    return v == "random" ? Pattern::RANDOM : v == "strided" ? Pattern::STRIDED : Pattern::LINEAR;
  }();
  p.base = cfg.get<uint64_t>(prefix + ".base", d.base, "first bus address of the window");
  p.size = cfg.get<uint64_t>(prefix + ".size_bytes", d.size,
                             "bytes of the window (the pattern wraps inside it)");
  p.request_bytes = cfg.get<uint32_t>(prefix + ".request_bytes", d.request_bytes,
                                      "bytes per request (addresses aligned to it)");
  p.stride_bytes = cfg.get<uint64_t>(prefix + ".stride_bytes", d.stride_bytes,
                                     "strided pattern: bytes between consecutive requests");
  p.read_fraction = cfg.get<double>(prefix + ".read_fraction", d.read_fraction,
                                    "share of reads, 0..1 (the rest are writes)");
  p.interval_cycles = cfg.get<uint64_t>(
      prefix + ".interval_cycles", d.interval_cycles,
      "open loop: a request every this many cycles; 0: closed loop (outstanding)");
  p.outstanding = cfg.get<uint32_t>(prefix + ".outstanding", d.outstanding,
                                    "closed loop: requests in flight (each issues its next "
                                    "request when its response is back)");
  p.start_cycle =
      cfg.get<uint64_t>(prefix + ".start_cycle", d.start_cycle, "cycle of the first request");
  p.stop_cycle = cfg.get<uint64_t>(prefix + ".stop_cycle", d.stop_cycle,
                                   "no request at or after this cycle; 0: until the run ends");
  p.max_requests = cfg.get<uint64_t>(prefix + ".max_requests", d.max_requests,
                                     "stop after this many requests; 0: no limit");
  p.seed = cfg.get<uint64_t>(prefix + ".seed", d.seed,
                             "seed of the random pattern and the read/write mix");
  if (const std::string why = problem(p); !why.empty())
    throw ConfigError(fmt::format("{}: {}", prefix, why));
  return p;
}

TrafficGenerator::TrafficGenerator(const sc_core::sc_module_name& name, const Params& params,
                                   StatGroup* parent, const std::string& stats_name)
    : sc_core::sc_module(name), out("out"), m_params(params), m_rng(params.seed) {
  if (const std::string why = problem(params); !why.empty())
    throw std::invalid_argument(fmt::format("traffic generator '{}': {}", this->name(), why));
  m_slots = params.size / params.request_bytes;
  m_data.assign(params.request_bytes, 0x5a);
  const std::string group = stats_name.empty() ? std::string(basename()) : stats_name;
  if (parent) {
    m_stats = &parent->group(group);
  } else {
    m_own_stats = std::make_unique<StatGroup>(group);
    m_stats = m_own_stats.get();
  }
  StatGroup& s = *m_stats;
  m_requests = &s.counter("requests", "transactions", "requests issued");
  m_reads = &s.counter("reads", "transactions", "read requests");
  m_writes = &s.counter("writes", "transactions", "write requests");
  m_bytes = &s.counter("bytes", "bytes", "bytes of the requests answered without error");
  m_errors = &s.counter("errors", "transactions", "requests answered with an error");
  m_latency = &s.auto_histogram("latency_cycles", "cycles",
                                "cycles from issue to response (bus and memory)", 64);
  s.formula("bandwidth", "bytes/cycle", "bytes per cycle from the first issue to the last response",
            [this] {
              const uint64_t span = m_last_done > m_first_issue ? m_last_done - m_first_issue : 0;
              return span ? static_cast<double>(m_bytes->value()) / static_cast<double>(span) : 0.0;
            });
  SC_HAS_PROCESS(TrafficGenerator);
  SC_THREAD(run);
}

TrafficGenerator::~TrafficGenerator() = default;

uint64_t TrafficGenerator::next_random() { // splitmix64: the same sequence on every host
  uint64_t z = (m_rng += 0x9e3779b97f4a7c15u);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
  return z ^ (z >> 31);
}

uint64_t TrafficGenerator::address(uint64_t n) {
  const Params& p = m_params;
  uint64_t offset = 0;
  switch (p.pattern) {
  case Pattern::LINEAR:
    offset = (n % m_slots) * p.request_bytes;
    break;
  case Pattern::RANDOM:
    offset = (next_random() % m_slots) * p.request_bytes;
    break;
  case Pattern::STRIDED: {
    // n * stride modulo the window, without overflow for any n and stride.
    const unsigned __int128 at = static_cast<unsigned __int128>(n) * p.stride_bytes;
    offset = static_cast<uint64_t>(at % (m_slots * p.request_bytes));
    offset -= offset % p.request_bytes;
    break;
  }
  }
  return p.base + offset;
}

void TrafficGenerator::run() {
  const Params& p = m_params;
  const uint64_t ticks = p.cycle.value();
  const bool open_loop = p.interval_cycles != 0;
  std::vector<uint64_t> ready(open_loop ? 1 : p.outstanding, p.start_cycle); // per stream
  tlm::tlm_generic_payload tx;
  for (uint64_t n = 0; p.max_requests == 0 || n < p.max_requests; ++n) {
    size_t stream = 0;
    uint64_t at = 0;
    if (open_loop) {
      at = p.start_cycle + n * p.interval_cycles;
    } else {
      stream = static_cast<size_t>(std::min_element(ready.begin(), ready.end()) - ready.begin());
      at = ready[stream];
    }
    if (p.stop_cycle != 0 && at >= p.stop_cycle)
      break;
    // Keep the local offset below one quantum: wait up to the issue cycle when it is further.
    const uint64_t now = sc_core::sc_time_stamp().value();
    const uint64_t at_ticks = at * ticks;
    if (at_ticks > now && at_ticks - now >= p.quantum_cycles * ticks)
      wait(sc_core::sc_time::from_value(at_ticks - now));
    const uint64_t now2 = sc_core::sc_time_stamp().value();
    sc_core::sc_time delay = sc_core::sc_time::from_value(at_ticks > now2 ? at_ticks - now2 : 0);

    const bool read = p.read_fraction >= 1.0 ||
                      (p.read_fraction > 0.0 &&
                       static_cast<double>(next_random() >> 11) * 0x1.0p-53 < p.read_fraction);
    tx.set_command(read ? tlm::TLM_READ_COMMAND : tlm::TLM_WRITE_COMMAND);
    tx.set_address(address(n));
    tx.set_data_ptr(m_data.data());
    tx.set_data_length(p.request_bytes);
    tx.set_streaming_width(p.request_bytes);
    tx.set_byte_enable_ptr(nullptr);
    tx.set_dmi_allowed(false);
    tx.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    out->b_transport(tx, delay);

    ++*m_requests;
    ++*(read ? m_reads : m_writes);
    if (tx.is_response_error()) {
      if (m_errors->value() == 0)
        log_warning(name(), "{} of {} bytes at {:#x}: {}", read ? "read" : "write", p.request_bytes,
                    tx.get_address(), tx.get_response_string());
      ++*m_errors;
    } else {
      *m_bytes += p.request_bytes;
    }
    const uint64_t done_ticks = sc_core::sc_time_stamp().value() + delay.value();
    const uint64_t done = std::max(at + 1, (done_ticks + ticks - 1) / ticks); // >= 1 cycle
    m_latency->sample_integer(done - at);
    if (n == 0)
      m_first_issue = at;
    m_last_done = std::max(m_last_done, done);
    if (!open_loop)
      ready[stream] = done;
  }
  m_finished = true;
}

} // namespace vp
