#pragma once
/// A bare-metal RV32 executable read with libelf: loadable segments, entry point and the
/// symbol table (for "func+0x1c" fault reports, per-function statistics and `tohost`).

#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cpu {

/// A file that is not a loadable RV32 RISC-V executable; the message names file and field.
class ElfError : public std::runtime_error {
public:
  using runtime_error::runtime_error;
};

class ElfImage {
public:
  struct Segment {
    uint32_t addr;             ///< load address (p_paddr)
    uint32_t mem_size;         ///< p_memsz; bytes past data.size() are zero
    std::vector<uint8_t> data; ///< p_filesz bytes from the file
    bool executable;
  };
  struct Symbol {
    std::string name;
    uint32_t addr;
    uint32_t size;
    bool is_function;
  };
  /// An address range the loader may write ([base, base + size)).
  struct Region {
    uint64_t base;
    uint64_t size;
  };
  using WriteFn = std::function<void(uint32_t addr, const uint8_t* data, uint32_t size)>;

  /// Reads and validates `path` (throws ElfError).
  static ElfImage load_file(const std::string& path);
  /// Same for an in-memory file; `name` is used in error messages.
  static ElfImage load_memory(const std::vector<uint8_t>& bytes, const std::string& name);

  /// Throws ElfError unless every segment lies inside one of `regions`.
  void check_fits(const std::vector<Region>& regions) const;
  /// Writes every segment through `write`, zero-filling mem_size past the file bytes.
  void write_segments(const WriteFn& write) const;

  uint32_t entry() const { return m_entry; }
  const std::vector<Segment>& segments() const { return m_segments; }
  const std::vector<Symbol>& symbols() const { return m_symbols; }
  const std::string& name() const { return m_name; }
  std::optional<uint32_t> symbol_address(const std::string& name) const;
  /// "main+0x1c" for the symbol containing (or else nearest below) `addr`; hex address alone
  /// when no symbol is at or below it.
  std::string symbolize(uint32_t addr) const;
  /// The function or object symbol containing `addr`, or nullptr.
  const Symbol* symbol_at(uint32_t addr) const;

private:
  std::string m_name;
  uint32_t m_entry = 0;
  std::vector<Segment> m_segments;
  std::vector<Symbol> m_symbols; // sorted by address
};

} // namespace cpu
