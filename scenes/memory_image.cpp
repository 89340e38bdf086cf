#include "scenes/memory_image.h"

#include "scenes/scene_error.h"

#include <fmt/format.h>

namespace scene {

const MemoryRegion& MemoryImage::place(const std::string& name, uint64_t size, uint64_t align,
                                       std::shared_ptr<const std::vector<uint8_t>> data) {
  if (align == 0 || (align & (align - 1)) != 0)
    throw SceneError(
        fmt::format("memory image: region '{}': alignment {} is not a power of two", name, align));
  if (find(name))
    throw SceneError(fmt::format("memory image: region '{}' placed twice", name));
  const uint64_t base = (m_next + align - 1) & ~(align - 1);
  if (base > m_limit || size > m_limit - base)
    throw SceneError(
        fmt::format("memory image: region '{}' of {} bytes at 0x{:x} passes the end of "
                    "memory at 0x{:x}",
                    name, size, base, m_limit));
  m_regions.push_back({name, base, size, std::move(data)});
  m_next = base + size;
  return m_regions.back();
}

const MemoryRegion& MemoryImage::add(const std::string& name,
                                     std::shared_ptr<const std::vector<uint8_t>> data,
                                     uint64_t align) {
  const uint64_t size = data ? data->size() : 0;
  return place(name, size, align, std::move(data));
}

const MemoryRegion& MemoryImage::add_zero(const std::string& name, uint64_t size, uint64_t align) {
  return place(name, size, align, nullptr);
}

void MemoryImage::set_data(const std::string& name,
                           std::shared_ptr<const std::vector<uint8_t>> data) {
  for (MemoryRegion& r : m_regions)
    if (r.name == name) {
      if (!data || data->size() != r.size)
        throw SceneError(fmt::format("memory image: region '{}' is {} bytes, new data is {}", name,
                                     r.size, data ? data->size() : 0));
      r.data = std::move(data);
      return;
    }
  throw SceneError(fmt::format("memory image: no region '{}'", name));
}

const MemoryRegion* MemoryImage::find(const std::string& name) const {
  for (const MemoryRegion& r : m_regions)
    if (r.name == name)
      return &r;
  return nullptr;
}

} // namespace scene
