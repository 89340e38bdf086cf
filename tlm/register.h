#pragma once
/// One 32-bit memory-mapped register: its value, the per-field access policy (as bit masks)
/// and the behaviour the owning model binds to bus reads and writes (VCML `reg<u32>` style).

#include "tlm/register_spec.h"

#include <cstdint>
#include <functional>
#include <string>

namespace vp {

class Register {
public:
  /// Called on a bus read; returns the register's new value (masked to its fields), which the
  /// read then returns through the read mask. Debug reads do not call it.
  using ReadHandler = std::function<uint32_t()>;
  /// Called on a bus write after the access policy updated the value; `get()` is `new_value`.
  /// Single-pulse bits are set in `new_value` and cleared when the handler returns.
  using WriteHandler = std::function<void(uint32_t old_value, uint32_t new_value)>;

  /// Element `index` of `spec`. Throws std::invalid_argument naming the register on bad fields.
  Register(const RegisterSpec& spec, uint32_t index, const std::string& owner);

  const std::string& name() const { return m_name; } ///< "CTRL", or "SCRATCH[2]" in an array
  uint32_t offset() const { return m_offset; }
  uint32_t index() const { return m_index; }
  uint32_t reset_value() const { return m_reset; }
  const RegisterSpec& spec() const { return *m_spec; }

  /// Hardware-side access: no policy, no handlers. Bits outside every field stay 0.
  uint32_t get() const { return m_value; }
  void set(uint32_t value) { m_value = value & m_defined_mask; }
  void set_bits(uint32_t mask) { set(m_value | mask); }
  void clear_bits(uint32_t mask) { m_value &= ~mask; }
  /// The bits under `mask` (a field mask), shifted down to bit 0; set_field() is its inverse.
  uint32_t field(uint32_t mask) const;
  void set_field(uint32_t mask, uint32_t value);
  void reset() { m_value = m_reset; }
  /// Replaces the reset value, e.g. read-only geometry set from the run's config; reset()
  /// and the bank's reset() then restore it.
  void set_reset_value(uint32_t value) { m_reset = value & m_defined_mask; }

  Register& on_read(ReadHandler handler);
  Register& on_write(WriteHandler handler);
  template <typename T>
  Register& on_read(T* host, uint32_t (T::*fn)()) {
    return on_read([host, fn]() { return (host->*fn)(); });
  }
  template <typename T>
  Register& on_read(const T* host, uint32_t (T::*fn)() const) {
    return on_read([host, fn]() { return (host->*fn)(); });
  }
  template <typename T>
  Register& on_write(T* host, void (T::*fn)(uint32_t, uint32_t)) {
    return on_write([host, fn](uint32_t o, uint32_t n) { (host->*fn)(o, n); });
  }
  /// Before a bus read/write of this register the bank calls its sync function with the
  /// transaction's delay (latency included), so the model acts at the access's simulated time.
  Register& sync_on_read(bool on = true);
  Register& sync_on_write(bool on = true);
  bool syncs_on_read() const { return m_sync_on_read; }
  bool syncs_on_write() const { return m_sync_on_write; }

  uint32_t defined_mask() const { return m_defined_mask; }
  uint32_t readable_mask() const { return m_read_mask; }
  uint32_t writable_mask() const { return m_write_mask | m_w1c_mask | m_w1s_mask | m_wclr_mask; }
  bool is_writable() const { return writable_mask() != 0; }

  /// Bus read: handler, read mask, read-clear. The bank has checked the access.
  uint32_t bus_read();
  /// Bus write: policy per field, handler, single-pulse clear. The bank has checked the access.
  void bus_write(uint32_t data);

private:
  const RegisterSpec* m_spec;
  std::string m_name;
  uint32_t m_offset;
  uint32_t m_index;
  uint32_t m_reset = 0;
  uint32_t m_value = 0;
  uint32_t m_defined_mask = 0;
  uint32_t m_read_mask = 0;
  uint32_t m_write_mask = 0; ///< RW and WO bits: take the written data
  uint32_t m_w1c_mask = 0;
  uint32_t m_w1s_mask = 0;
  uint32_t m_wclr_mask = 0;
  uint32_t m_rclr_mask = 0;
  uint32_t m_pulse_mask = 0;
  bool m_sync_on_read = false;
  bool m_sync_on_write = false;
  ReadHandler m_on_read;
  WriteHandler m_on_write;

  void add_field(const FieldSpec& field, const std::string& owner);
};

} // namespace vp
