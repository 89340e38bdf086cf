#pragma once
/// Named memory regions placed from the boot descriptor's fixed address, ready for the
/// platform to copy into global memory (and label in traces and statistics).

#include "firmware/include/platform_map.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace scene {

struct MemoryRegion {
  std::string name;
  uint64_t base = 0;
  uint64_t size = 0;
  /// Contents (size bytes); null for a zero-filled region (e.g. the framebuffer).
  std::shared_ptr<const std::vector<uint8_t>> data;
};

class MemoryImage {
public:
  static constexpr uint64_t DEFAULT_BASE = PLATFORM_BOOT_DESCRIPTOR; // the firmware's address
  static constexpr uint64_t DEFAULT_LIMIT = 0x100000000u;            // end of the 2 GiB DRAM window

  explicit MemoryImage(uint64_t base = DEFAULT_BASE, uint64_t limit = DEFAULT_LIMIT)
      : m_next(base), m_limit(limit) {}

  /// Places a region at the next `align`-aligned address; throws SceneError past the limit.
  const MemoryRegion& add(const std::string& name, std::shared_ptr<const std::vector<uint8_t>> data,
                          uint64_t align = 64);
  const MemoryRegion& add_zero(const std::string& name, uint64_t size, uint64_t align = 64);
  /// Replaces a region's contents with the same number of bytes.
  void set_data(const std::string& name, std::shared_ptr<const std::vector<uint8_t>> data);

  const std::vector<MemoryRegion>& regions() const { return m_regions; }
  const MemoryRegion* find(const std::string& name) const;
  uint64_t end() const { return m_next; }

private:
  const MemoryRegion& place(const std::string& name, uint64_t size, uint64_t align,
                            std::shared_ptr<const std::vector<uint8_t>> data);
  std::vector<MemoryRegion> m_regions;
  uint64_t m_next;
  uint64_t m_limit;
};

} // namespace scene
