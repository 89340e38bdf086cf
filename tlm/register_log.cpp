#include "tlm/register_log.h"

#include "tlm/initiator.h"
#include "tlm/trace.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>

namespace vp {

RegisterLog::RegisterLog(const std::string& key, const std::string& path,
                         const sc_core::sc_time& cycle, Trace* trace)
    : m_path(path), m_file(open_output_file(key, path, "register log", 1 << 16)),
      m_cycle_ps(
          std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(cycle.to_seconds() * 1e12)))),
      m_trace(trace) {}

void RegisterLog::attach(RegisterBank& bank, std::string block, uint64_t base) {
  const uint32_t track = m_trace ? m_trace->track("registers", block) : 0;
  m_blocks.push_back({&bank, std::move(block), base, track});
  bank.set_observer(this);
}

void RegisterLog::flush() {
  std::fflush(m_file.get());
}

std::string RegisterLog::format_fields(const Register& reg, uint32_t value) {
  const RegisterSpec& spec = reg.spec();
  std::string out;
  if (spec.num_fields == 1 && spec.fields[0].width == 32)
    return out; // the value is the field
  for (size_t i = 0; i < spec.num_fields; ++i) {
    const FieldSpec& f = spec.fields[i];
    const uint32_t v = (value & f.mask()) >> f.lsb;
    if (!out.empty())
      out += ' ';
    if (f.width <= 16)
      out += fmt::format("{}.{}={}", reg.name(), f.name, v);
    else
      out += fmt::format("{}.{}=0x{:x}", reg.name(), f.name, v);
  }
  return out;
}

std::string RegisterLog::response_text(tlm::tlm_response_status status) {
  switch (status) {
  case tlm::TLM_OK_RESPONSE:
    return "OK";
  case tlm::TLM_ADDRESS_ERROR_RESPONSE:
    return "TLM_ADDRESS_ERROR_RESPONSE (no register there)";
  case tlm::TLM_BURST_ERROR_RESPONSE:
    return "TLM_BURST_ERROR_RESPONSE (only aligned 32-bit accesses)";
  case tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE:
    return "TLM_BYTE_ENABLE_ERROR_RESPONSE (partial byte enables)";
  case tlm::TLM_COMMAND_ERROR_RESPONSE:
    return "TLM_COMMAND_ERROR_RESPONSE (read-only register)";
  case tlm::TLM_GENERIC_ERROR_RESPONSE:
    return "TLM_GENERIC_ERROR_RESPONSE (no data pointer)";
  case tlm::TLM_INCOMPLETE_RESPONSE:
    return "TLM_INCOMPLETE_RESPONSE";
  }
  return "?";
}

std::string RegisterLog::format_line(const Access& a) {
  std::string out = a.time_ps % 1000 == 0
                        ? fmt::format("{} ns", a.time_ps / 1000)
                        : fmt::format("{}.{:03} ns", a.time_ps / 1000, a.time_ps % 1000);
  out += fmt::format(" cycle {} {} {} {} ", a.cycle, a.initiator, a.block,
                     a.is_write ? "write" : "read");
  out += a.reg ? a.reg->name() : std::string("?");
  out += fmt::format("@0x{:03x}", a.offset);
  if (a.bytes != 4)
    out += fmt::format(" ({} byte{})", a.bytes, a.bytes == 1 ? "" : "s");
  if (a.has_value) {
    out += fmt::format(" 0x{:08x}", a.value);
    if (a.reg && a.bytes == 4) {
      const std::string fields = format_fields(*a.reg, a.value);
      if (!fields.empty())
        out += ' ' + fields;
    }
  }
  out += ' ';
  out += response_text(a.response);
  return out;
}

void RegisterLog::on_access(const RegisterBank& bank, const tlm::tlm_generic_payload& gp,
                            const sc_core::sc_time& start, const Register* reg) {
  const Block* block = nullptr;
  for (const Block& b : m_blocks)
    if (b.bank == &bank)
      block = &b;
  if (!block || !(gp.is_read() || gp.is_write()))
    return;
  const InitiatorTag* tag = InitiatorTag::of(gp);
  Access a;
  // sc_time values are in the time resolution's units; the log wants picoseconds.
  a.time_ps = static_cast<uint64_t>(std::llround(start.to_seconds() * 1e12));
  a.cycle = a.time_ps / m_cycle_ps;
  a.initiator = tag ? std::string_view(tag->name()) : std::string_view("?");
  a.block = block->name;
  a.is_write = gp.is_write();
  a.reg = reg;
  a.offset = gp.get_address();
  a.bytes = gp.get_data_length();
  a.response = gp.get_response_status();
  a.has_value = gp.get_data_ptr() && a.bytes <= 4 && (a.is_write || gp.is_response_ok());
  if (a.has_value)
    std::memcpy(&a.value, gp.get_data_ptr(), a.bytes); // little-endian host, as the bus
  const std::string line = format_line(a);
  std::fputs(line.c_str(), m_file.get());
  std::fputc('\n', m_file.get());
  ++m_lines;

  if (m_trace && m_trace->wants(a.time_ps, tag) &&
      m_trace->wants_address(block->base + a.offset, a.bytes)) {
    const sc_core::sc_time latency = bank.access_latency();
    std::string args = fmt::format("\"initiator\":{},\"offset\":\"0x{:x}\",\"response\":{}",
                                   Trace::json_string(a.initiator), a.offset,
                                   Trace::json_string(response_text(a.response)));
    if (a.has_value) {
      args += fmt::format(",\"value\":\"0x{:08x}\"", a.value);
      if (reg && a.bytes == 4)
        args += ",\"fields\":" + Trace::json_string(format_fields(*reg, a.value));
    }
    m_trace->slice(
        block->track, fmt::format("{} {}", a.is_write ? "write" : "read", reg ? reg->name() : "?"),
        a.time_ps, static_cast<uint64_t>(std::llround(latency.to_seconds() * 1e12)), tag, args);
  }
}

} // namespace vp
