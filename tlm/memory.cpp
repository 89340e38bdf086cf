#include "tlm/memory.h"

#include "tlm/log.h"
#include "tlm/trace.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace vp {

namespace {

uint64_t ceil_div(uint64_t a, uint64_t b) {
  return (a + b - 1) / b;
}

bool is_power_of_two(uint64_t v) {
  return v != 0 && (v & (v - 1)) == 0;
}

unsigned log2_exact(uint64_t v) {
  unsigned bits = 0;
  while ((uint64_t{1} << bits) < v)
    ++bits;
  return bits;
}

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

} // namespace

Memory::Memory(const sc_core::sc_module_name& name, const Params& params, StatGroup* parent)
    : sc_core::sc_module(name), m_params(params), in("in") {
  if (const std::string why = problem(params); !why.empty())
    throw std::invalid_argument(fmt::format("memory '{}': {}", this->name(), why));
  m_clock = CycleClock(params.cycle);
  m_per_beat = Divider(params.bytes_per_cycle);
  m_cycle_ps = static_cast<uint64_t>(std::llround(params.cycle.to_seconds() * 1e12));
  m_interleave_bits = log2_exact(params.interleave_bytes);
  m_module_mask = params.modules > 1 && is_power_of_two(params.modules) ? params.modules - 1 : 0;
  m_pages.resize(static_cast<size_t>(ceil_div(params.size, PAGE_SIZE)));
  m_shared.resize(m_pages.size(), nullptr);
  m_timelines.assign(params.modules, ReservationTimeline(params.max_intervals));
  m_module_bytes.assign(params.modules, 0);
  m_module_addr.assign(params.modules, 0);
  if (params.timing == Timing::DRAM) {
    m_row_bits = log2_exact(params.dram.row_bytes);
    m_banks.resize(size_t{params.modules} * params.dram.banks);
    for (Bank& b : m_banks)
      b.timeline = ReservationTimeline(params.max_intervals);
  }

  m_stats = parent ? std::make_unique<StatGroup>(*parent, basename())
                   : std::make_unique<StatGroup>(basename());
  StatGroup& s = *m_stats;
  m_reads = &s.counter("reads", "transactions", "read transactions (b_transport)");
  m_writes = &s.counter("writes", "transactions", "write transactions (b_transport)");
  m_errors = &s.counter("errors", "transactions", "transactions answered with an error");
  m_unlabelled_read = &s.counter("unlabelled_bytes_read", "bytes", "bytes read outside labels");
  m_unlabelled_written =
      &s.counter("unlabelled_bytes_written", "bytes", "bytes written outside labels");
  s.formula("pages", "pages", "backing pages allocated (64 KiB each)",
            [this] { return static_cast<double>(m_pages_allocated); });
  s.formula("shared_pages", "pages",
            "pages read from a loader's buffer without a copy (copied when first written)",
            [this] { return static_cast<double>(m_pages_shared); });
  s.formula("bandwidth", "bytes/cycle", "bytes read and written per elapsed cycle", [this] {
    double bytes = 0;
    for (const ModuleStats& ms : m_module_stats)
      bytes += static_cast<double>(ms.bytes_read->value() + ms.bytes_written->value());
    const uint64_t elapsed = elapsed_cycles();
    return elapsed ? bytes / static_cast<double>(elapsed) : 0.0;
  });
  for (uint32_t m = 0; m < params.modules; ++m) {
    StatGroup& g = s.child(fmt::format("module{}", m));
    ModuleStats ms{};
    ms.accesses = &g.counter("accesses", "transactions", "accesses touching this module");
    ms.bytes_read = &g.counter("bytes_read", "bytes", "bytes read from this module");
    ms.bytes_written = &g.counter("bytes_written", "bytes", "bytes written to this module");
    ms.queue_cycles = &g.auto_histogram("queue_cycles", "cycles",
                                        "cycles from request to first beat (contention)", 64);
    g.formula("busy_cycles", "cycles", "beat cycles reserved",
              [this, m] { return static_cast<double>(m_timelines[m].busy_cycles()); });
    g.formula("utilisation", "ratio", "busy cycles / elapsed cycles", [this, m] {
      const uint64_t elapsed = elapsed_cycles();
      return elapsed ? static_cast<double>(m_timelines[m].busy_cycles()) / elapsed : 0.0;
    });
    const Counter* rd = ms.bytes_read;
    const Counter* wr = ms.bytes_written;
    g.formula("bandwidth", "bytes/cycle", "bytes read and written per elapsed cycle",
              [this, rd, wr] {
                const uint64_t elapsed = elapsed_cycles();
                return elapsed ? static_cast<double>(rd->value() + wr->value()) / elapsed : 0.0;
              });
    if (params.timing == Timing::DRAM) {
      ms.row_hits = &g.counter("row_hits", "accesses", "accesses to the row open in their bank");
      ms.row_misses = &g.counter("row_misses", "accesses",
                                 "accesses that opened a row in a precharged bank (tRCD)");
      ms.row_conflicts = &g.counter("row_conflicts", "accesses",
                                    "accesses that closed another row first (tRP + tRCD)");
      const Counter* h = ms.row_hits;
      const Counter* mi = ms.row_misses;
      const Counter* c = ms.row_conflicts;
      g.formula("row_hit_rate", "ratio", "row hits / accesses", [h, mi, c] {
        const uint64_t all = h->value() + mi->value() + c->value();
        return all ? static_cast<double>(h->value()) / static_cast<double>(all) : 0.0;
      });
    }
    m_module_stats.push_back(ms);
  }
  m_region_stats = &s.child("regions");
  m_initiators_group = &s.child("initiators");
  index_regions();

  in.register_b_transport(this, &Memory::b_transport);
  in.register_transport_dbg(this, &Memory::transport_dbg);
  in.register_get_direct_mem_ptr(this, &Memory::get_direct_mem_ptr);
}

Memory::~Memory() = default;

std::string Memory::problem(const Params& p) {
  if (p.size == 0 || p.size > (uint64_t{1} << 36))
    return fmt::format("size_bytes {} is not in 1..2^36", p.size);
  if (p.modules == 0)
    return "modules must be at least 1";
  if (!is_power_of_two(p.interleave_bytes))
    return fmt::format("interleave_bytes {} is not a power of two", p.interleave_bytes);
  if (p.bytes_per_cycle == 0)
    return "bytes_per_cycle must be at least 1";
  if (p.latency_cycles == 0)
    return "latency_cycles must be at least 1";
  if (p.cycle.value() == 0)
    return "the cycle must be longer than the time resolution";
  if (p.max_intervals < 2)
    return "max_intervals must be at least 2";
  if (p.timing == Timing::DRAM) {
    if (p.dram.banks == 0 || p.dram.banks > 1024)
      return fmt::format("dram.banks {} is not in 1..1024", p.dram.banks);
    if (!is_power_of_two(p.dram.row_bytes) || p.dram.row_bytes > (uint64_t{1} << 20))
      return fmt::format("dram.row_bytes {} is not a power of two up to 1 MiB", p.dram.row_bytes);
  }
  return {};
}

Memory::Params Memory::params_from(Config& cfg, const std::string& prefix,
                                   const sc_core::sc_time& cycle) {
  return params_from(cfg, prefix, cycle, Params{});
}

Memory::Params Memory::params_from(Config& cfg, const std::string& prefix,
                                   const sc_core::sc_time& cycle, const Params& defaults) {
  const Params& d = defaults;
  Params p;
  p.size = cfg.get<uint64_t>(prefix + ".size_bytes", d.size, "bytes of address space");
  p.modules = cfg.get<uint32_t>(prefix + ".modules", d.modules, "memory modules (M)");
  p.interleave_bytes = cfg.get<uint64_t>(prefix + ".interleave_bytes", d.interleave_bytes,
                                         "bytes per module before the next (power of two)");
  p.bytes_per_cycle =
      cfg.get<uint32_t>(prefix + ".bytes_per_cycle", d.bytes_per_cycle, "bandwidth per module (B)");
  p.latency_cycles = cfg.get<uint32_t>(prefix + ".latency_cycles", d.latency_cycles,
                                       "cycles of an unloaded single-beat access (L)");
  p.max_intervals = cfg.get<uint64_t>(prefix + ".max_intervals", d.max_intervals,
                                      "busy intervals kept per module (docs/timing.md)");
  p.timing = cfg.get_enum(prefix + ".timing", d.timing == Timing::DRAM ? "dram" : "fixed",
                          {"fixed", "dram"},
                          "fixed: every access takes L plus its beats; dram: banks with a row "
                          "buffer each (" +
                              prefix + ".dram.*)") == "dram"
                 ? Timing::DRAM
                 : Timing::FIXED;
  const std::string dp = prefix + ".dram";
  p.dram.banks = cfg.get<uint32_t>(dp + ".banks", d.dram.banks, "DRAM banks per module");
  p.dram.row_bytes = cfg.get<uint64_t>(dp + ".row_bytes", d.dram.row_bytes,
                                       "bytes of a DRAM row (per bank; a power of two)");
  p.dram.trcd_cycles = cfg.get<uint32_t>(dp + ".trcd_cycles", d.dram.trcd_cycles,
                                         "tRCD: cycles to open a row in a precharged bank");
  p.dram.trp_cycles =
      cfg.get<uint32_t>(dp + ".trp_cycles", d.dram.trp_cycles, "tRP: cycles to close a row");
  p.dram.page_policy =
      cfg.get_enum(dp + ".page_policy", d.dram.page_policy == PagePolicy::OPEN ? "open" : "closed",
                   {"open", "closed"},
                   "open: a row stays open until another is needed; closed: precharged after "
                   "every access") == "open"
          ? PagePolicy::OPEN
          : PagePolicy::CLOSED;
  p.cycle = cycle;
  if (const std::string why = problem(p); !why.empty())
    throw ConfigError(fmt::format("{}: {}", prefix, why));
  return p;
}

void Memory::reset() {
  for (auto& t : m_timelines)
    t.clear();
  for (Bank& b : m_banks) {
    b.timeline.clear();
    b.open_row = Bank::NO_ROW;
    b.ready = 0;
  }
  m_last_done = 0;
  m_stats->reset();
}

void Memory::set_trace(Trace* trace, uint64_t bus_base) {
  m_trace = trace;
  m_trace_base = bus_base;
  m_tracks.clear();
  if (trace)
    for (uint32_t m = 0; m < m_params.modules; ++m)
      m_tracks.push_back(trace->track(basename(), fmt::format("module{}", m)));
}

void Memory::set_timed(bool timed) {
  if (timed == m_params.timed)
    return;
  m_params.timed = timed;
  if (m_dmi_granted) {
    m_dmi_granted = false;
    in->invalidate_direct_mem_ptr(0, m_params.size - 1);
  }
}

void Memory::label_region(const std::string& name, uint64_t base, uint64_t size) {
  if (size == 0 || base >= m_params.size || size > m_params.size - base)
    throw std::out_of_range(
        fmt::format("memory '{}': region '{}' [0x{:x}, +0x{:x}) leaves the memory (size 0x{:x})",
                    this->name(), name, base, size, m_params.size));
  auto pos = std::lower_bound(m_regions.begin(), m_regions.end(), base,
                              [](const Region& r, uint64_t b) { return r.base < b; });
  auto clash = [&](const Region& r) {
    throw std::invalid_argument(fmt::format(
        "memory '{}': region '{}' [0x{:x}, 0x{:x}) overlaps region '{}' [0x{:x}, 0x{:x})",
        this->name(), name, base, base + size, r.name, r.base, r.end));
  };
  if (pos != m_regions.end() && pos->base < base + size)
    clash(*pos);
  if (pos != m_regions.begin() && std::prev(pos)->end > base)
    clash(*std::prev(pos));
  StatGroup& g = m_region_stats->child(name);
  Region r{name, base, base + size,
           &g.counter("bytes_read", "bytes", "bytes read from this region"),
           &g.counter("bytes_written", "bytes", "bytes written to this region")};
  m_regions.insert(pos, std::move(r));
  m_last_region = 0;
  index_regions();
}

void Memory::index_regions() {
  m_byte_counters.clear();
  m_byte_counters.push_back({m_unlabelled_read, m_unlabelled_written});
  for (const Region& r : m_regions)
    m_byte_counters.push_back({r.bytes_read, r.bytes_written});
  m_page_label.assign(m_pages.size(), 1); // no region touches the page
  for (size_t k = 0; k < m_regions.size(); ++k) {
    const Region& r = m_regions[k];
    const uint16_t label = k + 2 <= UINT16_MAX ? static_cast<uint16_t>(k + 2) : 0;
    for (uint64_t page = r.base >> PAGE_BITS; page <= (r.end - 1) >> PAGE_BITS; ++page) {
      const bool whole = (page << PAGE_BITS) >= r.base && ((page + 1) << PAGE_BITS) <= r.end;
      m_page_label[static_cast<size_t>(page)] = whole ? label : 0;
    }
  }
}

namespace {
/// Whether the `n` bytes at `p` are all zero (eight at a time).
bool all_zero(const uint8_t* p, uint64_t n) {
  uint64_t i = 0;
  for (; i + 8 <= n; i += 8) {
    uint64_t w;
    std::memcpy(&w, p + i, 8);
    if (w)
      return false;
  }
  for (; i < n; ++i)
    if (p[i])
      return false;
  return true;
}
} // namespace

uint8_t* Memory::page_for_write(uint64_t page) {
  auto& p = m_pages[static_cast<size_t>(page)];
  if (!p) {
    p = std::make_unique<uint8_t[]>(PAGE_SIZE); // value-initialised: zero
    ++m_pages_allocated;
    if (const uint8_t*& shared = m_shared[static_cast<size_t>(page)]) {
      std::memcpy(p.get(), shared, PAGE_SIZE); // copy on write (or on a DMI grant)
      shared = nullptr;
      --m_pages_shared;
    }
  }
  return p.get();
}

inline const uint8_t* Memory::page_for_read(uint64_t page) const {
  const auto& p = m_pages[static_cast<size_t>(page)];
  return p ? p.get() : m_shared[static_cast<size_t>(page)];
}

void Memory::share(uint64_t addr, uint64_t size, const uint8_t* bytes,
                   std::shared_ptr<const void> owner) {
  if (addr > m_params.size || size > m_params.size - addr)
    throw std::out_of_range(fmt::format("memory '{}': sharing {} bytes at 0x{:x} leaves 0..0x{:x}",
                                        name(), size, addr, m_params.size));
  // Whole pages that hold no data yet are backed by the caller's bytes; the rest is copied.
  const uint64_t end = addr + size;
  const uint64_t first_full = (addr + PAGE_SIZE - 1) & ~(PAGE_SIZE - 1);
  const uint64_t last_full = end & ~(PAGE_SIZE - 1);
  if (first_full >= last_full) {
    copy_in(addr, bytes, size);
    return;
  }
  copy_in(addr, bytes, first_full - addr);
  for (uint64_t a = first_full; a < last_full; a += PAGE_SIZE) {
    const size_t page = static_cast<size_t>(a >> PAGE_BITS);
    const uint8_t* src = bytes + (a - addr);
    if (m_pages[page]) {
      std::memcpy(m_pages[page].get(), src, PAGE_SIZE);
    } else {
      if (!m_shared[page])
        ++m_pages_shared;
      m_shared[page] = src;
    }
  }
  copy_in(last_full, bytes + (last_full - addr), end - last_full);
  m_owners.push_back(std::move(owner));
}

void Memory::copy_in(uint64_t addr, const uint8_t* src, uint64_t size) {
  while (size > 0) {
    const uint64_t off = addr & (PAGE_SIZE - 1);
    const uint64_t n = std::min(size, PAGE_SIZE - off);
    // Zeros into an untouched page change nothing it reads: it stays unallocated (a loader's
    // zero-filled segment, bss, costs no memory).
    if (page_for_read(addr >> PAGE_BITS) || !all_zero(src, n))
      std::memcpy(page_for_write(addr >> PAGE_BITS) + off, src, static_cast<size_t>(n));
    addr += n;
    src += n;
    size -= n;
  }
}

void Memory::copy_out(uint64_t addr, uint8_t* dst, uint64_t size) const {
  while (size > 0) {
    const uint64_t off = addr & (PAGE_SIZE - 1);
    const uint64_t n = std::min(size, PAGE_SIZE - off);
    if (const uint8_t* p = page_for_read(addr >> PAGE_BITS))
      std::memcpy(dst, p + off, static_cast<size_t>(n));
    else
      std::memset(dst, 0, static_cast<size_t>(n));
    addr += n;
    dst += n;
    size -= n;
  }
}

void Memory::write(uint64_t addr, const void* data, uint64_t size) {
  if (addr > m_params.size || size > m_params.size - addr)
    throw std::out_of_range(fmt::format("memory '{}': write of {} bytes at 0x{:x} leaves 0..0x{:x}",
                                        name(), size, addr, m_params.size));
  copy_in(addr, static_cast<const uint8_t*>(data), size);
}

void Memory::read(uint64_t addr, void* data, uint64_t size) const {
  if (addr > m_params.size || size > m_params.size - addr)
    throw std::out_of_range(fmt::format("memory '{}': read of {} bytes at 0x{:x} leaves 0..0x{:x}",
                                        name(), size, addr, m_params.size));
  copy_out(addr, static_cast<uint8_t*>(data), size);
}

void Memory::masked_access(tlm::tlm_generic_payload& tx) {
  const uint64_t addr = tx.get_address();
  const unsigned len = tx.get_data_length();
  const unsigned char* be = tx.get_byte_enable_ptr();
  const unsigned be_len = tx.get_byte_enable_length();
  unsigned char* data = tx.get_data_ptr();
  const bool is_write = tx.is_write();
  // The byte enables repeat every be_len bytes; usually be_len >= len (no repetition), and
  // runs are skipped eight enables at a time.
  auto enabled = [&](unsigned i) { return be[be_len >= len ? i : i % be_len] == TLM_BYTE_ENABLED; };
  auto run_end = [&](unsigned i, bool want) {
    if (be_len >= len)
      for (uint64_t w; i + 8 <= len; i += 8) {
        std::memcpy(&w, be + i, 8);
        const uint64_t ones = ~w; // a zero byte where the enable is TLM_BYTE_ENABLED (0xff)
        const bool none_enabled = ((ones - 0x0101010101010101u) & ~ones & 0x8080808080808080u) == 0;
        if (want ? ones != 0 : !none_enabled)
          break;
      }
    while (i < len && enabled(i) == want)
      ++i;
    return i;
  };
  // One copy per run of enabled bytes; within one backing page (the usual case) the page is
  // looked up once, and allocated (writes) only when a byte is enabled, as copy_in() does.
  const uint64_t page = addr >> PAGE_BITS;
  const bool one_page = page == (addr + len - 1) >> PAGE_BITS;
  const uint64_t offset = addr & (PAGE_SIZE - 1);
  uint8_t* bytes = nullptr;
  for (unsigned i = run_end(0, false); i < len; i = run_end(i, false)) {
    const unsigned end = run_end(i, true);
    if (!one_page) {
      if (is_write)
        copy_in(addr + i, data + i, end - i);
      else
        copy_out(addr + i, data + i, end - i);
    } else if (is_write) {
      if (!bytes)
        bytes = page_for_write(page) + offset;
      std::memcpy(bytes + i, data + i, end - i);
    } else if (const uint8_t* p = page_for_read(page)) {
      std::memcpy(data + i, p + offset + i, end - i);
    } else {
      std::memset(data + i, 0, end - i);
    }
    i = end;
  }
}

bool Memory::reject(tlm::tlm_generic_payload& tx, tlm::tlm_response_status status,
                    const char* why) {
  tx.set_response_status(status);
  ++*m_errors;
  log_warning(name(), "{} of {} bytes at 0x{:x}: {}", command_name(tx.get_command()),
              tx.get_data_length(), tx.get_address(), why);
  return false;
}

inline void Memory::count_region_bytes(uint64_t addr, uint64_t size, bool is_write) {
  const uint64_t page = addr >> PAGE_BITS;
  if (page == (addr + size - 1) >> PAGE_BITS) {
    if (const uint16_t label = m_page_label[static_cast<size_t>(page)]) {
      const ByteCounters& c = m_byte_counters[label - 1];
      *(is_write ? c.written : c.read) += size;
      return;
    }
  }
  count_region_bytes_by_search(addr, size, is_write);
}

void Memory::count_region_bytes_by_search(uint64_t addr, uint64_t size, bool is_write) {
  const uint64_t end = addr + size;
  if (m_last_region < m_regions.size()) {
    const Region& r = m_regions[m_last_region];
    if (addr >= r.base && end <= r.end) {
      *(is_write ? r.bytes_written : r.bytes_read) += size;
      return;
    }
  }
  uint64_t labelled = 0;
  auto it = std::upper_bound(m_regions.begin(), m_regions.end(), addr,
                             [](uint64_t a, const Region& r) { return a < r.end; });
  for (; it != m_regions.end() && it->base < end; ++it) {
    const uint64_t n = std::min(end, it->end) - std::max(addr, it->base);
    *(is_write ? it->bytes_written : it->bytes_read) += n;
    labelled += n;
    m_last_region = static_cast<size_t>(it - m_regions.begin());
  }
  if (labelled < size)
    *(is_write ? m_unlabelled_written : m_unlabelled_read) += size - labelled;
}

uint64_t Memory::elapsed_cycles() const {
  return std::max<uint64_t>(sc_core::sc_time_stamp().value() / m_clock.cycle_ticks(), m_last_done);
}

Memory::InitiatorStats& Memory::new_initiator_stats(const InitiatorTag& tag) {
  if (tag.key() >= m_initiator_stats.size())
    m_initiator_stats.resize(tag.key() + 1);
  auto& st = m_initiator_stats[tag.key()];
  {
    StatGroup& g = m_initiators_group->group(tag.name());
    st = std::make_unique<InitiatorStats>();
    st->requests = &g.counter("requests", "transactions",
                              "transactions from this initiator (functional mode: also those "
                              "reported for its direct accesses)");
    st->bytes_read = &g.counter("bytes_read", "bytes", "bytes this initiator read");
    st->bytes_written = &g.counter("bytes_written", "bytes", "bytes this initiator wrote");
    st->queue_cycles = &g.auto_histogram(
        "queue_cycles", "cycles", "cycles from request to first beat in its slowest module", 64);
    const Counter* rd = st->bytes_read;
    const Counter* wr = st->bytes_written;
    g.formula("bandwidth", "bytes/cycle", "bytes this initiator moved per elapsed cycle",
              [this, rd, wr] {
                const uint64_t elapsed = elapsed_cycles();
                return elapsed ? static_cast<double>(rd->value() + wr->value()) / elapsed : 0.0;
              });
  }
  return *st;
}

void Memory::account(uint64_t addr, uint64_t bytes, bool is_read, const InitiatorTag* tag) {
  if (bytes == 0 || addr >= m_params.size || bytes > m_params.size - addr)
    return;
  count_region_bytes(addr, bytes, !is_read);
  if (tag) {
    InitiatorStats& st = initiator_stats(*tag);
    ++*st.requests;
    *(is_read ? st.bytes_read : st.bytes_written) += bytes;
  }
  for (uint64_t a = addr, end = addr + bytes; a < end;) {
    const uint64_t next = std::min(end, ((a >> m_interleave_bits) + 1) << m_interleave_bits);
    const ModuleStats& ms = m_module_stats[module_of(a)];
    ++*ms.accesses;
    *(is_read ? ms.bytes_read : ms.bytes_written) += next - a;
    a = next;
  }
}

// reserve_module() and schedule() are b_transport's per-transaction path: inlined there, as a
// call and a stack frame each would cost about a twentieth of the whole transaction.
uint64_t Memory::open_row(size_t m, uint64_t addr, uint64_t start, Bank*& bank) {
  const Dram& d = m_params.dram;
  // The module-local address: interleave chunks of this module are contiguous in it.
  const uint64_t local = ((addr >> m_interleave_bits) / m_params.modules << m_interleave_bits) |
                         (addr & (m_params.interleave_bytes - 1));
  const uint64_t row_index = local >> m_row_bits;
  Bank& b = m_banks[m * d.banks + row_index % d.banks];
  bank = &b;
  const uint64_t row = row_index / d.banks;
  const ModuleStats& ms = m_module_stats[m];
  b.timeline.prune(m_clock.now_cycle());
  uint64_t prepare = 0; // bank cycles before the column access
  if (d.page_policy == PagePolicy::OPEN && b.open_row == row) {
    ++*ms.row_hits;
  } else if (b.open_row == Bank::NO_ROW) {
    ++*ms.row_misses;
    prepare = d.trcd_cycles;
  } else {
    ++*ms.row_conflicts;
    prepare = uint64_t{d.trp_cycles} + d.trcd_cycles;
  }
  if (prepare) {
    const auto g = b.timeline.reserve_contiguous(start, prepare);
    b.ready = g.end;
    b.open_row = row;
    return g.end;
  }
  return std::max(start, b.ready); // a hit waits for the activation that opened its row
}

// reserve_module() and schedule() are b_transport's per-transaction path: inlined there, as a
// call and a stack frame each would cost about a twentieth of the whole transaction.
[[gnu::always_inline]] inline uint64_t
Memory::reserve_module(size_t m, uint64_t addr, uint64_t bytes, uint64_t start, bool is_write) {
  ReservationTimeline& tl = m_timelines[m];
  tl.prune(m_clock.now_cycle()); // no request can start before the current simulation time
  Bank* bank = nullptr;          // DRAM timing: the bank of this access
  const uint64_t data_start =
      __builtin_expect(m_banks.empty(), 1) ? start : open_row(m, addr, start, bank);
  const auto grant = tl.reserve(data_start, m_per_beat.ceil_quotient(bytes));
  const ModuleStats& ms = m_module_stats[m];
  ++*ms.accesses;
  *(is_write ? ms.bytes_written : ms.bytes_read) += bytes;
  ms.queue_cycles->sample_integer(grant.first - start);
  m_queue_scratch = std::max(m_queue_scratch, grant.first - start);
  if (__builtin_expect(bank != nullptr, 0) && m_params.dram.page_policy == PagePolicy::CLOSED) {
    // Auto-precharge after the column access: the bank is busy for tRP.
    if (m_params.dram.trp_cycles)
      bank->timeline.reserve_contiguous(grant.end, m_params.dram.trp_cycles);
    bank->open_row = Bank::NO_ROW;
  }
  if (__builtin_expect(m_trace != nullptr, 0))
    m_trace->complete(m_tracks[m], is_write ? "write" : "read", grant.first * m_cycle_ps,
                      (grant.end - grant.first) * m_cycle_ps, m_trace_base + addr, bytes,
                      m_trace_tag);
  return grant.end - 1 + m_params.latency_cycles;
}

[[gnu::always_inline]] inline uint64_t Memory::schedule(uint64_t addr, uint64_t size,
                                                        uint64_t start, bool is_write) {
  const uint64_t first_chunk = addr >> m_interleave_bits;
  const uint64_t last_chunk = (addr + size - 1) >> m_interleave_bits;
  uint64_t done = 0;
  if (first_chunk == last_chunk) {
    done = reserve_module(chunk_module(first_chunk), addr, size, start, is_write);
  } else {
    // Bytes per module, then one reservation per touched module (modules work in parallel).
    const uint64_t chunk = m_params.interleave_bytes;
    for (uint64_t c = first_chunk; c <= last_chunk; ++c) {
      const uint64_t lo = std::max(addr, c * chunk);
      const uint64_t hi = std::min(addr + size, (c + 1) * chunk);
      const size_t m = chunk_module(c);
      if (m_module_bytes[m] == 0)
        m_module_addr[m] = lo;
      m_module_bytes[m] += hi - lo;
    }
    for (size_t m = 0; m < m_params.modules; ++m) {
      if (m_module_bytes[m] == 0)
        continue;
      done =
          std::max(done, reserve_module(m, m_module_addr[m], m_module_bytes[m], start, is_write));
      m_module_bytes[m] = 0;
    }
  }
  m_last_done = std::max(m_last_done, done);
  return done;
}

void Memory::b_transport(tlm::tlm_generic_payload& tx, sc_core::sc_time& delay) {
  const uint64_t addr = tx.get_address();
  const uint64_t len = tx.get_data_length();
  if (len == 0 || addr >= m_params.size || len > m_params.size - addr) {
    reject(tx, tlm::TLM_ADDRESS_ERROR_RESPONSE, "outside the memory");
    return;
  }
  if (tx.get_streaming_width() < len) {
    reject(tx, tlm::TLM_BURST_ERROR_RESPONSE, "streaming width below the data length");
    return;
  }
  const tlm::tlm_command cmd = tx.get_command();
  if (cmd == tlm::TLM_IGNORE_COMMAND) {
    tx.set_response_status(tlm::TLM_OK_RESPONSE);
    return;
  }
  const bool is_write = cmd == tlm::TLM_WRITE_COMMAND;
  if (tx.get_byte_enable_ptr() && tx.get_byte_enable_length() > 0)
    masked_access(tx);
  else if (is_write)
    copy_in(addr, tx.get_data_ptr(), len);
  else
    copy_out(addr, tx.get_data_ptr(), len);
  ++*(is_write ? m_writes : m_reads);
  count_region_bytes(addr, len, is_write);
  InitiatorStats* who = nullptr;
  const InitiatorTag* tag = InitiatorTag::of(tx);
  m_trace_tag = tag;
  if (tag) {
    who = &initiator_stats(*tag);
    ++*who->requests;
    *(is_write ? who->bytes_written : who->bytes_read) += len;
  }

  if (m_params.timed) {
    const uint64_t start = m_clock.cycles_ceil(m_clock.now() + delay.value());
    m_queue_scratch = 0;
    delay = m_clock.until(schedule(addr, len, start, is_write));
    if (who)
      who->queue_cycles->sample_integer(m_queue_scratch);
  }
  tx.set_dmi_allowed(!m_params.timed);
  tx.set_response_status(tlm::TLM_OK_RESPONSE);
}

unsigned int Memory::transport_dbg(tlm::tlm_generic_payload& tx) {
  const uint64_t addr = tx.get_address();
  if (addr >= m_params.size)
    return 0;
  const uint64_t len = std::min<uint64_t>(tx.get_data_length(), m_params.size - addr);
  if (tx.is_write())
    copy_in(addr, tx.get_data_ptr(), len);
  else if (tx.is_read())
    copy_out(addr, tx.get_data_ptr(), len);
  tx.set_response_status(tlm::TLM_OK_RESPONSE);
  return static_cast<unsigned int>(len);
}

bool Memory::get_direct_mem_ptr(tlm::tlm_generic_payload& tx, tlm::tlm_dmi& dmi) {
  const uint64_t addr = tx.get_address();
  if (m_params.timed || addr >= m_params.size) {
    // Denied for the whole memory: timed accesses must go through b_transport.
    dmi.set_granted_access(tlm::tlm_dmi::DMI_ACCESS_NONE);
    dmi.set_start_address(0);
    dmi.set_end_address(m_params.size - 1);
    return false;
  }
  const uint64_t page = addr >> PAGE_BITS;
  const uint64_t start = page << PAGE_BITS;
  dmi.set_dmi_ptr(page_for_write(page));
  dmi.set_start_address(start);
  dmi.set_end_address(std::min(start + PAGE_SIZE, m_params.size) - 1);
  dmi.set_granted_access(tlm::tlm_dmi::DMI_ACCESS_READ_WRITE);
  dmi.set_read_latency(sc_core::SC_ZERO_TIME);
  dmi.set_write_latency(sc_core::SC_ZERO_TIME);
  m_dmi_granted = true;
  return true;
}

} // namespace vp
