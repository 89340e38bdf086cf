#pragma once
/// Command-line addresses, counts and memory dumps shared by `grugsim elf` and `grugsim kernel`.

#include "models/cpu/elf_image.h"

#include <cstdint>
#include <optional>
#include <string>

namespace cli {

/// A number, decimal or 0x.. hexadecimal (no sign, no spaces), no larger than `max`, or nothing.
std::optional<uint64_t> parse_number(const std::string& text, uint64_t max);

/// A count option's value: a number (decimal or 0x hex, no sign) in [min, max]; anything else
/// (negative, out of range, not a number) throws std::runtime_error naming the option, the
/// value and the accepted range. `meaning_of_zero` ("no limit") is added to the message.
uint64_t parse_count(const std::string& option, const std::string& text, uint64_t min, uint64_t max,
                     const std::string& meaning_of_zero = "");

/// An address given as a number or an ELF symbol; the error names the option and the input.
uint32_t resolve_address(const cpu::ElfImage& elf, const std::string& option,
                         const std::string& text);

/// --dump ADDR:BYTES=FILE, ADDR a number or a symbol of `elf`, BYTES a number of at least 1.
struct DumpSpec {
  uint32_t address = 0;
  uint32_t size = 0;
  std::string file;
  std::string spec; ///< as given, for messages
};
DumpSpec parse_dump(const cpu::ElfImage& elf, const std::string& spec);

/// Writes a dump's bytes to its file; the error (an OutputError) names the option and the file.
void write_dump(const DumpSpec& d, const uint8_t* data, size_t size);

} // namespace cli
