#pragma once
/// How semantics reach memory. exec() is a template over a memory type M with
///   template <typename T> MemStatus load(uint32_t addr, T& value);
///   template <typename T> MemStatus store(uint32_t addr, T value);
/// for T in {uint8_t, uint16_t, uint32_t}; accesses are naturally aligned (semantics trap on
/// misalignment first). The host core passes its DMI fast path, a SIMT lane its coalescer;
/// MemoryIf is the virtual adapter for tests and tools.

#include <cstdint>
#include <cstring>

namespace cpu {

enum class MemStatus : uint8_t {
  OK,
  FAULT,   ///< unmapped address or bus error: an access-fault exception
  OK_SYNC, ///< done, but the core must leave its fast loop and synchronise (MMIO, tohost)
};

class MemoryIf {
public:
  virtual ~MemoryIf() = default;
  virtual MemStatus read(uint32_t addr, void* data, unsigned size) = 0;
  virtual MemStatus write(uint32_t addr, const void* data, unsigned size) = 0;

  template <typename T>
  MemStatus load(uint32_t addr, T& value) {
    return read(addr, &value, sizeof(T));
  }
  template <typename T>
  MemStatus store(uint32_t addr, T value) {
    return write(addr, &value, sizeof(T));
  }
};

} // namespace cpu
