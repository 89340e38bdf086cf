#include "models/cpu/elf_image.h"

#include <fmt/format.h>
#include <gelf.h>
#include <libelf.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>

namespace cpu {

namespace {

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw ElfError(fmt::format("{}: {}", name, what));
}

struct ElfCloser {
  void operator()(Elf* e) const { elf_end(e); }
};

/// The section header table and the sections it describes must lie in the file: libelf
/// stops at a damaged table without an error, and the symbols (tohost with them) would be
/// silently lost. No table at all (e_shoff 0, e_shnum 0) is fine: a stripped file.
void check_section_headers(const std::vector<uint8_t>& bytes, const Elf32_Ehdr& eh,
                           const std::string& name) {
  if (eh.e_shoff == 0 && eh.e_shnum == 0)
    return;
  const uint64_t size = bytes.size();
  if (eh.e_shoff == 0)
    fail(name, fmt::format("e_shnum is {} but e_shoff is 0: no section header table", eh.e_shnum));
  if (eh.e_shoff < sizeof(Elf32_Ehdr))
    fail(name, fmt::format("e_shoff 0x{:x} points into the ELF header", eh.e_shoff));
  if (eh.e_shentsize != sizeof(Elf32_Shdr))
    fail(name, fmt::format("e_shentsize is {}, expected {}", eh.e_shentsize, sizeof(Elf32_Shdr)));
  const auto shdr = [&](uint64_t i) {
    Elf32_Shdr sh;
    std::memcpy(&sh, bytes.data() + eh.e_shoff + i * sizeof(Elf32_Shdr), sizeof(sh));
    return sh;
  };
  uint64_t count = eh.e_shnum;
  if (count == 0) { // extended numbering: section 0's sh_size holds the count
    if (uint64_t{eh.e_shoff} + sizeof(Elf32_Shdr) > size)
      fail(name, fmt::format("e_shoff 0x{:x}: section header 0 runs past the end of the file ({} "
                             "bytes): truncated",
                             eh.e_shoff, size));
    count = shdr(0).sh_size;
  }
  if (uint64_t{eh.e_shoff} + count * sizeof(Elf32_Shdr) > size)
    fail(name, fmt::format("e_shoff 0x{:x} + {} section headers of {} bytes run past the end of "
                           "the file ({} bytes): truncated",
                           eh.e_shoff, count, sizeof(Elf32_Shdr), size));
  if (eh.e_shstrndx != SHN_UNDEF && eh.e_shstrndx != SHN_XINDEX && eh.e_shstrndx >= count)
    fail(name, fmt::format("e_shstrndx {} is not a section (e_shnum {})", eh.e_shstrndx, count));
  for (uint64_t i = 1; i < count; ++i) {
    const Elf32_Shdr sh = shdr(i);
    if (sh.sh_type != SHT_NOBITS && sh.sh_type != SHT_NULL &&
        uint64_t{sh.sh_offset} + sh.sh_size > size)
      fail(name, fmt::format("section {} (sh_type {}): sh_offset 0x{:x} + sh_size 0x{:x} runs past "
                             "the end of the file ({} bytes): truncated",
                             i, sh.sh_type, sh.sh_offset, sh.sh_size, size));
    if (sh.sh_type == SHT_SYMTAB) {
      if (sh.sh_entsize != sizeof(Elf32_Sym))
        fail(name, fmt::format("symbol table (section {}): sh_entsize is {}, expected {}", i,
                               sh.sh_entsize, sizeof(Elf32_Sym)));
      if (sh.sh_link == 0 || sh.sh_link >= count || shdr(sh.sh_link).sh_type != SHT_STRTAB)
        fail(name, fmt::format("symbol table (section {}): sh_link {} is not a string table", i,
                               sh.sh_link));
    }
  }
}

} // namespace

ElfImage ElfImage::load_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    fail(path, fmt::format("cannot open: {}", std::strerror(errno)));
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
  return load_memory(bytes, path);
}

ElfImage ElfImage::load_memory(const std::vector<uint8_t>& bytes, const std::string& name) {
  if (elf_version(EV_CURRENT) == EV_NONE)
    fail(name, "libelf initialisation failed");
  if (bytes.size() < EI_NIDENT || std::memcmp(bytes.data(), ELFMAG, SELFMAG) != 0)
    fail(name, "not an ELF file (bad e_ident magic)");
  if (bytes[EI_CLASS] != ELFCLASS32)
    fail(name, fmt::format("e_ident[EI_CLASS] is {}, expected ELFCLASS32 (an RV32 executable)",
                           bytes[EI_CLASS] == ELFCLASS64 ? "ELFCLASS64" : "invalid"));
  if (bytes[EI_DATA] != ELFDATA2LSB)
    fail(name, "e_ident[EI_DATA] is not ELFDATA2LSB (little-endian)");
  if (bytes.size() < sizeof(Elf32_Ehdr))
    fail(name, fmt::format("truncated: {} bytes, smaller than the ELF header", bytes.size()));

  // elf_memory() wants a mutable buffer that outlives the descriptor: hand it a copy.
  std::vector<uint8_t> copy = bytes;
  std::unique_ptr<Elf, ElfCloser> elf(
      elf_memory(reinterpret_cast<char*>(copy.data()), copy.size()));
  if (!elf || elf_kind(elf.get()) != ELF_K_ELF)
    fail(name, fmt::format("not an ELF file: {}", elf_errmsg(-1)));
  const Elf32_Ehdr* eh = elf32_getehdr(elf.get());
  if (!eh)
    fail(name, fmt::format("bad ELF header: {}", elf_errmsg(-1)));
  if (eh->e_machine != EM_RISCV)
    fail(name, fmt::format("e_machine is {}, expected EM_RISCV (243)", eh->e_machine));
  if (eh->e_type != ET_EXEC)
    fail(name, fmt::format("e_type is {}, expected ET_EXEC (2): a statically linked executable",
                           eh->e_type));
  if (eh->e_version != EV_CURRENT)
    fail(name, fmt::format("e_version is {}, expected 1", eh->e_version));
  if (eh->e_phnum == 0)
    fail(name, "e_phnum is 0: no program headers to load");
  if (eh->e_phentsize != sizeof(Elf32_Phdr))
    fail(name, fmt::format("e_phentsize is {}, expected {}", eh->e_phentsize, sizeof(Elf32_Phdr)));
  if (uint64_t{eh->e_phoff} + uint64_t{eh->e_phnum} * eh->e_phentsize > bytes.size())
    fail(name, fmt::format("e_phoff 0x{:x} + {} program headers run past the end of the file "
                           "({} bytes): truncated",
                           eh->e_phoff, eh->e_phnum, bytes.size()));

  if (eh->e_phoff < sizeof(Elf32_Ehdr))
    fail(name, fmt::format("e_phoff 0x{:x} points into the ELF header", eh->e_phoff));
  check_section_headers(bytes, *eh, name);

  ElfImage img;
  img.m_name = name;
  img.m_entry = eh->e_entry;
  for (unsigned i = 0; i < eh->e_phnum; ++i) {
    // gelf copies the header out: the file's e_phoff need not be aligned.
    GElf_Phdr p;
    if (!gelf_getphdr(elf.get(), static_cast<int>(i), &p))
      fail(name, fmt::format("program header {}: {}", i, elf_errmsg(-1)));
    if (p.p_type != PT_LOAD || p.p_memsz == 0)
      continue;
    if (p.p_filesz > p.p_memsz)
      fail(name, fmt::format("program header {}: p_filesz 0x{:x} exceeds p_memsz 0x{:x}", i,
                             p.p_filesz, p.p_memsz));
    if (uint64_t{p.p_offset} + p.p_filesz > bytes.size())
      fail(name, fmt::format("program header {}: p_offset 0x{:x} + p_filesz 0x{:x} runs past the "
                             "end of the file ({} bytes): truncated",
                             i, p.p_offset, p.p_filesz, bytes.size()));
    if (uint64_t{p.p_paddr} + p.p_memsz > (uint64_t{1} << 32))
      fail(name, fmt::format("program header {}: p_paddr 0x{:x} + p_memsz 0x{:x} wraps the 32-bit "
                             "address space",
                             i, p.p_paddr, p.p_memsz));
    Segment seg;
    seg.addr = p.p_paddr;
    seg.mem_size = p.p_memsz;
    seg.data.assign(bytes.begin() + p.p_offset, bytes.begin() + p.p_offset + p.p_filesz);
    seg.executable = p.p_flags & PF_X;
    img.m_segments.push_back(std::move(seg));
  }
  if (img.m_segments.empty())
    fail(name, "no PT_LOAD segment with p_memsz > 0");

  // Symbols (optional: a stripped file just has none).
  Elf_Scn* scn = nullptr;
  while ((scn = elf_nextscn(elf.get(), scn)) != nullptr) {
    GElf_Shdr sh;
    if (!gelf_getshdr(scn, &sh))
      fail(name, fmt::format("bad section header: {}", elf_errmsg(-1)));
    if (sh.sh_type != SHT_SYMTAB)
      continue;
    if (sh.sh_offset + sh.sh_size > bytes.size())
      fail(name, fmt::format("symbol table at sh_offset 0x{:x} (sh_size 0x{:x}) runs past the end "
                             "of the file: truncated",
                             sh.sh_offset, sh.sh_size));
    Elf_Data* data = elf_getdata(scn, nullptr);
    if (!data)
      fail(name, fmt::format("cannot read the symbol table: {}", elf_errmsg(-1)));
    const size_t count = sh.sh_entsize ? sh.sh_size / sh.sh_entsize : 0;
    for (size_t i = 0; i < count; ++i) {
      GElf_Sym sym;
      if (!gelf_getsym(data, static_cast<int>(i), &sym))
        fail(name, fmt::format("symbol {}: {}", i, elf_errmsg(-1)));
      const int type = GELF_ST_TYPE(sym.st_info);
      if (sym.st_shndx == SHN_UNDEF ||
          (type != STT_FUNC && type != STT_OBJECT && type != STT_NOTYPE))
        continue;
      const char* sname = elf_strptr(elf.get(), sh.sh_link, sym.st_name);
      if (!sname || !*sname || sname[0] == '.' || (sname[0] == '$'))
        continue;
      img.m_symbols.push_back({sname, static_cast<uint32_t>(sym.st_value),
                               static_cast<uint32_t>(sym.st_size), type == STT_FUNC});
    }
  }
  std::stable_sort(img.m_symbols.begin(), img.m_symbols.end(),
                   [](const Symbol& a, const Symbol& b) { return a.addr < b.addr; });
  return img;
}

void ElfImage::check_fits(const std::vector<Region>& regions) const {
  for (size_t i = 0; i < m_segments.size(); ++i) {
    const Segment& s = m_segments[i];
    const bool fits = std::any_of(regions.begin(), regions.end(), [&](const Region& r) {
      return s.addr >= r.base && uint64_t{s.addr} + s.mem_size <= r.base + r.size;
    });
    if (!fits)
      fail(m_name, fmt::format("segment {} at p_paddr 0x{:08x} (p_memsz 0x{:x}) is outside memory",
                               i, s.addr, s.mem_size));
  }
}

void ElfImage::write_segments(const WriteFn& write) const {
  static const std::vector<uint8_t> zeros(64 * 1024, 0);
  for (const Segment& s : m_segments) {
    if (!s.data.empty())
      write(s.addr, s.data.data(), static_cast<uint32_t>(s.data.size()));
    for (uint32_t off = static_cast<uint32_t>(s.data.size()); off < s.mem_size;) {
      const uint32_t n = std::min<uint32_t>(s.mem_size - off, static_cast<uint32_t>(zeros.size()));
      write(s.addr + off, zeros.data(), n);
      off += n;
    }
  }
}

std::optional<uint32_t> ElfImage::symbol_address(const std::string& sym) const {
  for (const Symbol& s : m_symbols)
    if (s.name == sym)
      return s.addr;
  return std::nullopt;
}

const ElfImage::Symbol* ElfImage::symbol_at(uint32_t addr) const {
  auto it = std::upper_bound(m_symbols.begin(), m_symbols.end(), addr,
                             [](uint32_t a, const Symbol& s) { return a < s.addr; });
  // Prefer a sized symbol containing addr; else the nearest one below.
  const Symbol* nearest = nullptr;
  while (it != m_symbols.begin()) {
    --it;
    if (!nearest)
      nearest = &*it;
    if (it->size && addr < it->addr + it->size)
      return &*it;
    if (it->addr != nearest->addr)
      break;
  }
  return nearest;
}

std::string ElfImage::symbolize(uint32_t addr) const {
  const Symbol* s = symbol_at(addr);
  if (!s)
    return fmt::format("0x{:08x}", addr);
  if (addr == s->addr)
    return s->name;
  return fmt::format("{}+0x{:x}", s->name, addr - s->addr);
}

} // namespace cpu
