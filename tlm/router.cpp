#include "tlm/router.h"

#include "tlm/log.h"
#include "tlm/trace.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vp {

namespace {

const char* command_name(tlm::tlm_command cmd) {
  switch (cmd) {
  case tlm::TLM_READ_COMMAND:
    return "read";
  case tlm::TLM_WRITE_COMMAND:
    return "write";
  default:
    return "ignore";
  }
}

/// Makes `module` the parent of sc_objects created while it lives (sockets made after the
/// router's constructor, from the platform's constructor).
class HierarchyScope {
public:
  explicit HierarchyScope(sc_core::sc_module* module) {
    sc_core::sc_get_curr_simcontext()->hierarchy_push(module);
  }
  ~HierarchyScope() { sc_core::sc_get_curr_simcontext()->hierarchy_pop(); }
  HierarchyScope(const HierarchyScope&) = delete;
  HierarchyScope& operator=(const HierarchyScope&) = delete;
};

} // namespace

Router::Router(const sc_core::sc_module_name& name, const Params& params, StatGroup* parent)
    : sc_core::sc_module(name), m_params(params) {
  if (const std::string why = problem(params); !why.empty())
    throw std::invalid_argument(fmt::format("router '{}': {}", this->name(), why));
  m_clock = CycleClock(params.cycle);
  m_per_beat = Divider(params.width_bytes);
  m_cycle_ps = static_cast<uint64_t>(std::llround(params.cycle.to_seconds() * 1e12));
  if (!params.crossbar)
    m_timelines.emplace_back(params.max_intervals);
  m_stats = parent ? std::make_unique<StatGroup>(*parent, basename())
                   : std::make_unique<StatGroup>(basename());
  m_stats->formula("busy_cycles", "cycles", "beat cycles reserved on the bus (all timelines)",
                   [this] {
                     uint64_t busy = 0;
                     for (const auto& t : m_timelines)
                       busy += t.busy_cycles();
                     return static_cast<double>(busy);
                   });
}

Router::~Router() = default;

std::string Router::problem(const Params& p) {
  if (p.width_bytes == 0)
    return "width_bytes must be at least 1";
  if (p.latency_cycles == 0)
    return "latency_cycles must be at least 1";
  if (p.cycle.value() == 0)
    return "the cycle must be longer than the time resolution";
  if (p.max_intervals < 2)
    return "max_intervals must be at least 2";
  return {};
}

Router::Params Router::params_from(Config& cfg, const std::string& prefix,
                                   const sc_core::sc_time& cycle) {
  const Params d;
  Params p;
  p.width_bytes = cfg.get<uint32_t>(prefix + ".width_bytes", d.width_bytes, "bytes per bus cycle");
  p.latency_cycles = cfg.get<uint32_t>(prefix + ".latency_cycles", d.latency_cycles,
                                       "cycles from the last beat to the target");
  p.crossbar = cfg.get<bool>(prefix + ".crossbar", d.crossbar,
                             "contention per target port (true) or on one shared bus (false)");
  p.max_intervals = cfg.get<uint64_t>(prefix + ".max_intervals", d.max_intervals,
                                      "busy intervals kept per timeline (docs/timing.md)");
  p.cycle = cycle;
  if (const std::string why = problem(p); !why.empty())
    throw ConfigError(fmt::format("{}: {}", prefix, why));
  return p;
}

void Router::check_elaborating(const char* what) const {
  if (sc_core::sc_get_status() & ~(sc_core::SC_ELABORATION | sc_core::SC_BEFORE_END_OF_ELABORATION))
    throw std::logic_error(
        fmt::format("router '{}': {} is only possible during elaboration", name(), what));
}

Router::TargetSocket& Router::initiator_socket(const std::string& name) {
  for (size_t i = 0; i < m_initiator_names.size(); ++i)
    if (m_initiator_names[i] == name)
      return *m_initiators[i];
  check_elaborating("adding an initiator socket");
  const int id = static_cast<int>(m_initiators.size());
  {
    HierarchyScope scope(this);
    std::string socket_name = name; // "traffic.dma": its stats nest, its socket is traffic_dma
    std::replace(socket_name.begin(), socket_name.end(), '.', '_');
    m_initiators.push_back(std::make_unique<TargetSocket>(socket_name.c_str()));
  }
  TargetSocket& s = *m_initiators.back();
  s.register_b_transport(this, &Router::b_transport, id);
  s.register_transport_dbg(this, &Router::transport_dbg, id);
  s.register_get_direct_mem_ptr(this, &Router::get_direct_mem_ptr, id);
  m_initiator_names.push_back(name);

  m_initiator_stats.push_back(make_stats(m_stats->group(name)));
  m_socket_tags.push_back(std::make_unique<InitiatorTag>(name));
  return s;
}

Router::InitiatorStats Router::make_stats(StatGroup& g) {
  InitiatorStats st{};
  st.requests = &g.counter("requests", "transactions", "transactions from this initiator");
  st.reads = &g.counter("reads", "transactions", "read transactions");
  st.writes = &g.counter("writes", "transactions", "write transactions");
  st.bytes = &g.counter("bytes", "bytes", "bytes transferred");
  st.errors = &g.counter("errors", "transactions",
                         "transactions answered with an error response (an unmapped address, "
                         "a region's end crossed, or an error from the target)");
  st.queue_cycles = &g.auto_histogram("queue_cycles", "cycles",
                                      "cycles from request to bus grant (contention)", 64);
  st.latency_cycles =
      &g.auto_histogram("latency_cycles", "cycles",
                        "cycles from request to response, the target's included (timed mode)", 64);
  return st;
}

Router::InitiatorStats* Router::tag_stats(const InitiatorTag& tag) {
  if (tag.key() >= m_tag_stats.size())
    m_tag_stats.resize(tag.key() + 1);
  TagEntry& e = m_tag_stats[tag.key()];
  if (!e.seen) {
    e.seen = true;
    // A tag named like a socket counts under that socket's group alone.
    if (std::find(m_initiator_names.begin(), m_initiator_names.end(), tag.name()) ==
        m_initiator_names.end())
      e.stats = std::make_unique<InitiatorStats>(make_stats(m_stats->group(tag.name())));
  }
  return e.stats.get();
}

size_t Router::add_target_port(const std::string& name) {
  check_elaborating("adding a target port");
  const size_t port = m_ports.size();
  Port p;
  {
    HierarchyScope scope(this);
    p.socket = std::make_unique<InitiatorSocket>(name.c_str());
  }
  p.socket->register_invalidate_direct_mem_ptr(this, &Router::invalidate_direct_mem_ptr,
                                               static_cast<int>(port));
  p.target = nullptr;
  m_ports.push_back(std::move(p));
  if (m_params.crossbar)
    m_timelines.emplace_back(m_params.max_intervals);
  return port;
}

void Router::map(const std::string& name, uint64_t base, uint64_t size, TargetSocketBase& target,
                 uint64_t offset) {
  size_t port = m_ports.size();
  for (size_t i = 0; i < m_ports.size(); ++i)
    if (m_ports[i].target == &target)
      port = i;
  if (port == m_ports.size()) {
    const auto* object = dynamic_cast<const sc_core::sc_object*>(&target);
    const std::string target_name =
        object ? std::string(object->name()) : fmt::format("target{}", m_ports.size());
    std::string port_name = "to_" + target_name;
    std::replace(port_name.begin(), port_name.end(), '.', '_');
    port = add_target_port(port_name);
    m_ports[port].socket->bind(target);
    m_ports[port].target = &target;
  }
  map(name, base, size, port, offset);
}

void Router::map(const std::string& name, uint64_t base, uint64_t size, size_t port,
                 uint64_t offset) {
  check_elaborating("mapping a region");
  if (size == 0)
    throw std::invalid_argument(
        fmt::format("router '{}': region '{}' at 0x{:x} has size 0", this->name(), name, base));
  if (size - 1 > std::numeric_limits<uint64_t>::max() - base)
    throw std::invalid_argument(fmt::format(
        "router '{}': region '{}' at 0x{:x} of size 0x{:x} wraps around the address space",
        this->name(), name, base, size));
  if (port >= m_ports.size())
    throw std::invalid_argument(fmt::format("router '{}': region '{}' names port {}, only {} exist",
                                            this->name(), name, port, m_ports.size()));
  const Region r{name, base, base + (size - 1), port, offset};
  for (const Region& o : m_regions)
    if (r.base <= o.last && o.base <= r.last)
      throw std::invalid_argument(fmt::format(
          "router '{}': region '{}' [0x{:x}, 0x{:x}] overlaps region '{}' [0x{:x}, 0x{:x}]",
          this->name(), r.name, r.base, r.last, o.name, o.base, o.last));
  auto pos = std::lower_bound(m_regions.begin(), m_regions.end(), base,
                              [](const Region& a, uint64_t b) { return a.base < b; });
  m_regions.insert(pos, r);
  m_last_region = m_regions.size();
}

void Router::set_trace(Trace* trace) {
  m_trace = trace;
  m_tracks.clear();
}

uint32_t Router::trace_track(const InitiatorTag& tag) {
  if (tag.key() >= m_tracks.size())
    m_tracks.resize(tag.key() + 1, NO_TRACK);
  uint32_t& t = m_tracks[tag.key()];
  if (t == NO_TRACK)
    t = m_trace->track(basename(), tag.name());
  return t;
}

void Router::reset() {
  for (auto& t : m_timelines)
    t.clear();
  m_stats->reset();
}

const Router::Region* Router::decode_search(uint64_t addr) const {
  auto it = std::upper_bound(m_regions.begin(), m_regions.end(), addr,
                             [](uint64_t a, const Region& r) { return a < r.base; });
  if (it == m_regions.begin())
    return nullptr;
  --it;
  if (addr > it->last)
    return nullptr;
  m_last_region = static_cast<size_t>(it - m_regions.begin());
  return &*it;
}

void Router::b_transport(int id, tlm::tlm_generic_payload& tx, sc_core::sc_time& delay) {
  const InitiatorStats& st = m_initiator_stats[static_cast<size_t>(id)];
  const InitiatorTag* tag = InitiatorTag::of(tx);
  InitiatorStats* sub = tag ? tag_stats(*tag) : nullptr; // a core behind a shared port
  InitiatorTag::Scope scope(tx, tag ? nullptr : m_socket_tags[static_cast<size_t>(id)].get());
  const uint64_t addr = tx.get_address();
  const uint64_t len = tx.get_data_length();
  const Region* r = decode(addr);
  ++*st.requests;
  if (sub)
    ++*sub->requests;
  if (__builtin_expect(!r || (len > 0 && len - 1 > r->last - addr), 0)) {
    reject(id, tx, r);
    if (sub)
      ++*sub->errors;
    return;
  }
  Counter* const kind = tx.is_write() ? st.writes : tx.is_read() ? st.reads : nullptr;
  if (kind) {
    ++*kind;
    if (sub)
      ++*(tx.is_write() ? sub->writes : sub->reads);
  }
  *st.bytes += len;
  if (sub)
    *sub->bytes += len;

  uint64_t request = 0;
  if (m_params.timed) {
    request = m_clock.cycles_ceil(m_clock.now() + delay.value());
    ReservationTimeline& tl = m_timelines[m_params.crossbar ? r->port : 0];
    tl.prune(m_clock.now_cycle()); // no request can start before the current simulation time
    const auto grant = tl.reserve(request, std::max<uint64_t>(1, m_per_beat.ceil_quotient(len)));
    st.queue_cycles->sample_integer(grant.first - request);
    if (sub)
      sub->queue_cycles->sample_integer(grant.first - request);
    if (__builtin_expect(m_trace != nullptr, 0)) {
      const InitiatorTag& who = tag ? *tag : *m_socket_tags[static_cast<size_t>(id)];
      if (m_trace->wants(grant.first * m_cycle_ps, &who))
        m_trace->complete(trace_track(who), r->name, grant.first * m_cycle_ps,
                          (grant.end - grant.first) * m_cycle_ps, addr, len);
    }
    const uint64_t arrive = grant.end - 1 + m_params.latency_cycles;
    delay = m_clock.until(arrive);
  }
  tx.set_address(addr - r->base + r->offset);
  (*m_ports[r->port].socket)->b_transport(tx, delay);
  tx.set_address(addr);
  if (m_params.timed) {
    const uint64_t response = m_clock.cycles_ceil(m_clock.now() + delay.value());
    const uint64_t latency = response > request ? response - request : 0;
    st.latency_cycles->sample_integer(latency);
    if (sub)
      sub->latency_cycles->sample_integer(latency);
  }
  if (__builtin_expect(tx.is_response_error(), 0)) {
    ++*st.errors; // the target answered with an error (read-only register, bad size, ...)
    if (sub)
      ++*sub->errors;
  }
}

void Router::reject(int id, tlm::tlm_generic_payload& tx, const Region* r) {
  ++*m_initiator_stats[static_cast<size_t>(id)].errors;
  tx.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
  log_warning(name(), "{} {} of {} bytes at 0x{:x}: {}", m_initiator_names[static_cast<size_t>(id)],
              command_name(tx.get_command()), tx.get_data_length(), tx.get_address(),
              r ? fmt::format("crosses the end of region '{}'", r->name)
                : std::string("no region mapped"));
}

unsigned int Router::transport_dbg(int, tlm::tlm_generic_payload& tx) {
  const uint64_t addr = tx.get_address();
  const unsigned len = tx.get_data_length();
  const Region* r = decode(addr);
  if (!r) {
    tx.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    return 0;
  }
  // Clip to the region: debug accesses never reach a neighbouring target.
  const unsigned n = static_cast<unsigned>(std::min<uint64_t>(len - 1, r->last - addr) + 1);
  tx.set_address(addr - r->base + r->offset);
  tx.set_data_length(n);
  const unsigned done = (*m_ports[r->port].socket)->transport_dbg(tx);
  tx.set_address(addr);
  tx.set_data_length(len);
  return done;
}

bool Router::get_direct_mem_ptr(int, tlm::tlm_generic_payload& tx, tlm::tlm_dmi& dmi) {
  const uint64_t addr = tx.get_address();
  const Region* r = decode(addr);
  if (!r) {
    // Deny the whole hole around the address.
    auto next = std::upper_bound(m_regions.begin(), m_regions.end(), addr,
                                 [](uint64_t a, const Region& g) { return a < g.base; });
    dmi.set_granted_access(tlm::tlm_dmi::DMI_ACCESS_NONE);
    dmi.set_start_address(next == m_regions.begin() ? 0 : std::prev(next)->last + 1);
    dmi.set_end_address(next == m_regions.end() ? std::numeric_limits<uint64_t>::max()
                                                : next->base - 1);
    return false;
  }
  tx.set_address(addr - r->base + r->offset);
  const bool granted = (*m_ports[r->port].socket)->get_direct_mem_ptr(tx, dmi);
  tx.set_address(addr);
  // Target range -> this region's window of the target -> initiator addresses.
  const uint64_t window_lo = r->offset;
  const uint64_t window_hi = r->offset + (r->last - r->base);
  uint64_t lo = dmi.get_start_address();
  uint64_t hi = dmi.get_end_address();
  if (lo < window_lo) {
    if (dmi.get_dmi_ptr())
      dmi.set_dmi_ptr(dmi.get_dmi_ptr() + (window_lo - lo));
    lo = window_lo;
  }
  hi = std::min(hi, window_hi);
  dmi.set_start_address(lo - r->offset + r->base);
  dmi.set_end_address(hi - r->offset + r->base);
  if (granted && m_params.timed) {
    const sc_core::sc_time bus = m_params.cycle * m_params.latency_cycles;
    dmi.set_read_latency(dmi.get_read_latency() + bus);
    dmi.set_write_latency(dmi.get_write_latency() + bus);
  }
  return granted;
}

void Router::invalidate_direct_mem_ptr(int port, sc_dt::uint64 start, sc_dt::uint64 end) {
  for (const Region& r : m_regions) {
    if (r.port != static_cast<size_t>(port))
      continue;
    const uint64_t window_hi = r.offset + (r.last - r.base);
    const uint64_t lo = std::max<uint64_t>(start, r.offset);
    const uint64_t hi = std::min<uint64_t>(end, window_hi);
    if (lo > hi)
      continue;
    for (auto& s : m_initiators)
      (*s)->invalidate_direct_mem_ptr(lo - r.offset + r.base, hi - r.offset + r.base);
  }
}

} // namespace vp
