#include "tlm/register_array.h"

#include <fmt/format.h>

#include <stdexcept>

namespace vp {

Register& RegisterArray::operator[](uint32_t index) const {
  if (index >= m_elements.size())
    throw std::out_of_range(fmt::format("register array '{}': index {} is out of range (size {})",
                                        m_name, index, m_elements.size()));
  return *m_elements[index];
}

RegisterArray& RegisterArray::on_read(const ReadHandler& handler) {
  for (Register* r : m_elements) {
    const uint32_t i = r->index();
    r->on_read([handler, i]() { return handler(i); });
  }
  return *this;
}

RegisterArray& RegisterArray::on_write(const WriteHandler& handler) {
  for (Register* r : m_elements) {
    const uint32_t i = r->index();
    r->on_write([handler, i](uint32_t o, uint32_t n) { handler(i, o, n); });
  }
  return *this;
}

RegisterArray& RegisterArray::sync_on_read(bool on) {
  for (Register* r : m_elements)
    r->sync_on_read(on);
  return *this;
}

RegisterArray& RegisterArray::sync_on_write(bool on) {
  for (Register* r : m_elements)
    r->sync_on_write(on);
  return *this;
}

} // namespace vp
