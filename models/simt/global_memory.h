#pragma once
/// How the functional SIMT cluster reaches memory: direct host pointers per 4 KiB page where
/// the target grants them (DMI), else a word-by-word slow path (bus transport).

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
};

} // namespace simt
