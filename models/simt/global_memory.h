#pragma once
/// How the SIMT cluster reaches memory: direct host pointers per 4 KiB page where the target
/// grants them (DMI), else a slow path (bus transport); in timed mode, when the memory models
/// time, one timed transaction per coalesced segment.

#include "models/cpu/memory_if.h"

#include <cstdint>
#include <string>

namespace simt {

/// Why an access failed: `bus_error` when the target answered with an error other than
/// "no such address" (an access fault).
struct AccessError {
  std::string text;
  bool bus_error = false;
};

class GlobalMemory {
public:
  static constexpr unsigned PAGE_BITS = 12;
  virtual ~GlobalMemory() = default;
  /// Host pointer to the first byte of the readable and writable 4 KiB page at `page_addr`,
  /// or nullptr when the page has no direct access.
  virtual uint8_t* dmi_page(uint32_t page_addr) = 0;
  /// One naturally aligned access of `size` bytes (1, 2, 4); FAULT for an unmapped address
  /// or a bus error, with `error` describing it.
  virtual cpu::MemStatus access(uint32_t addr, void* data, unsigned size, bool is_write,
                                AccessError& error) = 0;
  /// Reads an instruction word for the decode cache (which stands for an instruction cache
  /// that always hits: no timing). Default: access().
  virtual bool fetch_word(uint32_t addr, uint32_t& word) {
    AccessError error;
    return access(addr, &word, 4, false, error) == cpu::MemStatus::OK;
  }
  /// Whether transaction() models time; when false the timed cores use their latency table
  /// (simt.memory_latency) and the direct path.
  virtual bool timed_transactions() const { return false; }
  /// One coalesced transaction of `size` bytes at `addr` requested at kernel cycle `cycle`;
  /// `byte_enable` (size bytes, 0xff: written) or nullptr for a write of every byte. Sets
  /// `done` to the kernel cycle the data is back (read) or written. Default: access() in
  /// naturally aligned pieces, done = cycle.
  virtual cpu::MemStatus transaction(uint32_t addr, uint8_t* data, const uint8_t* byte_enable,
                                     unsigned size, bool is_write, uint64_t cycle, uint64_t& done,
                                     AccessError& error);
  /// Bytes that moved through DMI pages (the direct path), one call per coalesced
  /// transaction, for the memory's traffic statistics. Default: nothing.
  virtual void account(uint32_t /*addr*/, uint32_t /*bytes*/, bool /*is_read*/) {}
  /// false when account() does nothing (then the direct path does not call it); asked at
  /// every kernel launch.
  virtual bool counts_traffic() const { return true; }
  /// The cluster core whose accesses follow (until the next call), for per-core attribution
  /// of bus and memory traffic. Default: nothing.
  virtual void set_source(uint32_t /*core*/) {}
};

} // namespace simt
