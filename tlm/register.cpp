#include "tlm/register.h"

#include <fmt/format.h>

#include <stdexcept>
#include <utility>

namespace vp {

namespace {
std::string element_name(const RegisterSpec& spec, uint32_t index) {
  return spec.count > 1 ? fmt::format("{}[{}]", spec.name, index) : std::string(spec.name);
}

unsigned lowest_bit(uint32_t mask) {
  unsigned bit = 0;
  while (bit < 32 && !(mask & (1u << bit)))
    ++bit;
  return bit;
}
} // namespace

Register::Register(const RegisterSpec& spec, uint32_t index, const std::string& owner)
    : m_spec(&spec), m_name(element_name(spec, index)), m_offset(spec.offset + index * spec.stride),
      m_index(index) {
  if (spec.num_fields == 0) {
    const FieldSpec whole{spec.name, 0, 32, spec.access, false, spec.reset};
    add_field(whole, owner);
  } else {
    for (size_t i = 0; i < spec.num_fields; ++i)
      add_field(spec.fields[i], owner);
  }
  if (m_reset != spec.reset)
    throw std::invalid_argument(fmt::format(
        "{}: register '{}': reset value 0x{:08x} disagrees with its fields' resets (0x{:08x})",
        owner, m_name, spec.reset, m_reset));
  m_value = m_reset;
}

void Register::add_field(const FieldSpec& f, const std::string& owner) {
  if (f.width == 0 || f.lsb + f.width > 32)
    throw std::invalid_argument(fmt::format("{}: register '{}': field '{}' [{}+:{}] is outside "
                                            "the 32-bit register",
                                            owner, m_name, f.name, f.lsb, f.width));
  const uint32_t mask = f.mask();
  if (m_defined_mask & mask)
    throw std::invalid_argument(
        fmt::format("{}: register '{}': field '{}' overlaps another field", owner, m_name, f.name));
  if (f.width < 32 && (f.reset >> f.width) != 0)
    throw std::invalid_argument(fmt::format("{}: register '{}': field '{}' reset 0x{:x} does not "
                                            "fit in {} bits",
                                            owner, m_name, f.name, f.reset, f.width));
  m_defined_mask |= mask;
  m_reset |= (f.reset << f.lsb) & mask;
  switch (f.access) {
  case Access::RO:
    m_read_mask |= mask;
    break;
  case Access::RW:
    m_read_mask |= mask;
    m_write_mask |= mask;
    break;
  case Access::WO:
    m_write_mask |= mask;
    break;
  case Access::W1C:
    m_read_mask |= mask;
    m_w1c_mask |= mask;
    break;
  case Access::W1S:
    m_read_mask |= mask;
    m_w1s_mask |= mask;
    break;
  case Access::WCLR:
    m_read_mask |= mask;
    m_wclr_mask |= mask;
    break;
  case Access::RCLR:
    m_read_mask |= mask;
    m_rclr_mask |= mask;
    break;
  }
  if (f.singlepulse)
    m_pulse_mask |= mask;
}

uint32_t Register::field(uint32_t mask) const {
  if (mask == 0)
    return 0; // no bits: and no shift by 32
  return (m_value & mask) >> lowest_bit(mask);
}

void Register::set_field(uint32_t mask, uint32_t value) {
  if (mask == 0)
    return;
  set((m_value & ~mask) | ((value << lowest_bit(mask)) & mask));
}

Register& Register::on_read(ReadHandler handler) {
  m_on_read = std::move(handler);
  return *this;
}

Register& Register::on_write(WriteHandler handler) {
  m_on_write = std::move(handler);
  return *this;
}

Register& Register::sync_on_read(bool on) {
  m_sync_on_read = on;
  return *this;
}

Register& Register::sync_on_write(bool on) {
  m_sync_on_write = on;
  return *this;
}

uint32_t Register::bus_read() {
  if (m_on_read)
    set(m_on_read());
  const uint32_t data = m_value & m_read_mask;
  m_value &= ~m_rclr_mask;
  return data;
}

void Register::bus_write(uint32_t data) {
  const uint32_t old_value = m_value;
  uint32_t v = (old_value & ~m_write_mask) | (data & m_write_mask);
  v &= ~(data & m_w1c_mask);
  v |= data & m_w1s_mask;
  v &= ~m_wclr_mask;
  m_value = v;
  if (m_on_write)
    m_on_write(old_value, v);
  m_value &= ~m_pulse_mask;
}

} // namespace vp
