#include "models/cli/memory_options.h"
#include "models/cli/command.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace cli {

std::optional<uint64_t> parse_number(const std::string& text, uint64_t max) {
  // Decimal, or hexadecimal after 0x, as the config keys read numbers: no sign, no spaces and
  // no octal (std::stoull's base 0 read "010" as 8 and wrapped "-1" to 2^64 - 1).
  const bool hex = text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X');
  const char* first = text.data() + (hex ? 2 : 0);
  const char* last = text.data() + text.size();
  uint64_t v = 0;
  const auto [ptr, ec] = std::from_chars(first, last, v, hex ? 16 : 10);
  if (first == last || ec != std::errc() || ptr != last || v > max)
    return std::nullopt;
  return v;
}

uint64_t parse_count(const std::string& option, const std::string& text, uint64_t min, uint64_t max,
                     const std::string& meaning_of_zero) {
  const std::optional<uint64_t> v = parse_number(text, max);
  if (v && *v >= min)
    return *v;
  throw std::runtime_error(fmt::format(
      "{} '{}': expected an integer from {} to {}{}", option, text, min, max,
      meaning_of_zero.empty() ? std::string() : fmt::format(" (0: {})", meaning_of_zero)));
}

uint32_t resolve_address(const cpu::ElfImage& elf, const std::string& option,
                         const std::string& text) {
  if (const auto v = parse_number(text, UINT32_MAX))
    return static_cast<uint32_t>(*v);
  if (const auto a = elf.symbol_address(text))
    return *a;
  std::vector<std::string> entries;
  for (const cpu::ElfImage::Symbol& s : elf.symbols())
    if (s.name.size() > 6 && s.name.compare(s.name.size() - 6, 6, "_entry") == 0)
      entries.push_back(s.name);
  std::sort(entries.begin(), entries.end());
  throw std::runtime_error(fmt::format(
      "{} '{}': not a number and no such symbol in {}{}", option, text, elf.name(),
      entries.empty() ? std::string()
                      : fmt::format(" (kernel entries: {})", fmt::join(entries, ", "))));
}

DumpSpec parse_dump(const cpu::ElfImage& elf, const std::string& spec) {
  const size_t colon = spec.find(':');
  const size_t eq = spec.find('=', colon == std::string::npos ? 0 : colon);
  std::optional<uint64_t> size;
  if (colon != std::string::npos && colon > 0 && eq != std::string::npos)
    size = parse_number(spec.substr(colon + 1, eq - colon - 1), UINT32_MAX);
  if (!size || *size == 0 || eq + 1 >= spec.size())
    throw std::runtime_error(fmt::format(
        "--dump {}: expected ADDR:BYTES=FILE (ADDR a number or a symbol, BYTES at least 1)", spec));
  DumpSpec d;
  d.address = resolve_address(elf, "--dump " + spec + ": ADDR", spec.substr(0, colon));
  d.size = static_cast<uint32_t>(*size);
  d.file = spec.substr(eq + 1);
  d.spec = spec;
  return d;
}

void write_dump(const DumpSpec& d, const uint8_t* data, size_t size) {
  std::ofstream out(d.file, std::ios::binary);
  if (!out || !out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size)))
    throw OutputError(fmt::format("--dump {}: cannot write '{}'", d.spec, d.file));
  out.close(); // a full disk shows only when the buffer is flushed
  if (!out)
    throw OutputError(fmt::format("--dump {}: cannot write '{}'", d.spec, d.file));
}

} // namespace cli
