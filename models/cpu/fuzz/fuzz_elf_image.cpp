/// libFuzzer target for cpu::ElfImage: any input must load or throw ElfError, never crash,
/// hang or allocate without bound. A loaded image is then used as the platform uses it:
/// checked against a memory map, written out segment by segment, symbolised.

#include "models/cpu/elf_image.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes(data, data + size);
  try {
    const cpu::ElfImage img = cpu::ElfImage::load_memory(bytes, "fuzz.elf");
    // 1 MiB of RAM at the platform's base: segments outside it are refused before writing.
    constexpr uint64_t BASE = 0x80000000u;
    constexpr uint64_t RAM = 1u << 20;
    img.check_fits({{BASE, RAM}});
    std::vector<uint8_t> ram(RAM);
    img.write_segments([&](uint32_t addr, const uint8_t* p, uint32_t n) {
      if (addr < BASE || addr - BASE + uint64_t{n} > RAM)
        std::abort(); // check_fits let a segment through that does not fit
      std::copy(p, p + n, ram.begin() + (addr - BASE));
    });
    for (const cpu::ElfImage::Symbol& s : img.symbols()) {
      (void)img.symbolize(s.addr);
      (void)img.symbolize(s.addr + s.size);
      (void)img.symbol_address(s.name);
    }
    (void)img.symbolize(img.entry());
  } catch (const cpu::ElfError&) {
  }
  return 0;
}
