#pragma once
/// The registers of one RegisterSpec: `count` copies `stride` bytes apart (a plain register
/// is an array of one). Handlers bound here receive the element index.

#include "tlm/register.h"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace vp {

class RegisterArray {
public:
  using ReadHandler = std::function<uint32_t(uint32_t index)>;
  using WriteHandler = std::function<void(uint32_t index, uint32_t old_value, uint32_t new_value)>;

  RegisterArray(std::string name, std::vector<Register*> elements)
      : m_name(std::move(name)), m_elements(std::move(elements)) {}

  const std::string& name() const { return m_name; }
  uint32_t size() const { return static_cast<uint32_t>(m_elements.size()); }
  /// Throws std::out_of_range naming the array and the index.
  Register& operator[](uint32_t index) const;

  RegisterArray& on_read(const ReadHandler& handler);
  RegisterArray& on_write(const WriteHandler& handler);
  template <typename T>
  RegisterArray& on_read(T* host, uint32_t (T::*fn)(uint32_t)) {
    return on_read([host, fn](uint32_t i) { return (host->*fn)(i); });
  }
  template <typename T>
  RegisterArray& on_write(T* host, void (T::*fn)(uint32_t, uint32_t, uint32_t)) {
    return on_write([host, fn](uint32_t i, uint32_t o, uint32_t n) { (host->*fn)(i, o, n); });
  }
  RegisterArray& sync_on_read(bool on = true);
  RegisterArray& sync_on_write(bool on = true);

private:
  std::string m_name;
  std::vector<Register*> m_elements;
};

} // namespace vp
