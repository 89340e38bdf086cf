#include "tlm/register_bank.h"

#include "tlm/log.h"

#include <fmt/format.h>

#include <cstring>
#include <stdexcept>

namespace vp {

namespace {
constexpr uint32_t WORD = 4;
constexpr uint32_t MAX_BLOCK_SIZE = 16u << 20; // a dense decode table stays small

bool all_bytes_enabled(const tlm::tlm_generic_payload& gp) {
  const unsigned char* be = gp.get_byte_enable_ptr();
  if (!be)
    return true;
  const unsigned be_len = gp.get_byte_enable_length();
  if (be_len == 0)
    return false;
  for (unsigned i = 0; i < gp.get_data_length(); ++i)
    if (be[i % be_len] != TLM_BYTE_ENABLED)
      return false;
  return true;
}

const char* command_name(const tlm::tlm_generic_payload& gp) {
  return gp.is_read() ? "read" : gp.is_write() ? "write" : "ignore";
}
} // namespace

RegisterBank::RegisterBank(const sc_core::sc_module_name& name, const RegisterBlockSpec& block,
                           const sc_core::sc_time& access_latency)
    : sc_core::sc_module(name), m_block(&block), m_latency(access_latency), in("in") {
  const std::string owner = fmt::format("register bank '{}' ({})", this->name(), block.name);
  if (block.size % WORD != 0 || block.size == 0 || block.size > MAX_BLOCK_SIZE)
    throw std::invalid_argument(
        fmt::format("{}: block size 0x{:x} must be a nonzero multiple of 4 up to 0x{:x}", owner,
                    block.size, MAX_BLOCK_SIZE));
  m_decode.assign(block.size / WORD, nullptr);
  m_arrays.reserve(block.num_registers);
  for (size_t s = 0; s < block.num_registers; ++s) {
    const RegisterSpec& spec = block.registers[s];
    if (spec.count == 0 || spec.offset % WORD != 0 ||
        (spec.count > 1 && (spec.stride < WORD || spec.stride % WORD != 0)))
      throw std::invalid_argument(fmt::format(
          "{}: register '{}': offset 0x{:x}, count {}, stride {} (need a word-aligned offset, "
          "count >= 1 and a word-multiple stride)",
          owner, spec.name, spec.offset, spec.count, spec.stride));
    std::vector<Register*> elements;
    for (uint32_t i = 0; i < spec.count; ++i) {
      const uint64_t offset = spec.offset + uint64_t(i) * spec.stride;
      if (offset + WORD > block.size)
        throw std::invalid_argument(
            fmt::format("{}: register '{}' element {} at 0x{:x} is outside the block (size 0x{:x})",
                        owner, spec.name, i, offset, block.size));
      Register*& slot = m_decode[offset / WORD];
      if (slot)
        throw std::invalid_argument(fmt::format("{}: register '{}' element {} at 0x{:x} overlaps "
                                                "register '{}'",
                                                owner, spec.name, i, offset, slot->name()));
      m_registers.push_back(std::make_unique<Register>(spec, i, owner));
      slot = m_registers.back().get();
      elements.push_back(slot);
    }
    m_arrays.emplace_back(spec.name, std::move(elements));
  }
  in.register_b_transport(this, &RegisterBank::b_transport);
  in.register_transport_dbg(this, &RegisterBank::transport_dbg);
}

Register& RegisterBank::reg(std::string_view name, uint32_t element) {
  return array(name)[element];
}

Register& RegisterBank::reg(size_t spec_index, uint32_t element) {
  return array(spec_index)[element];
}

RegisterArray& RegisterBank::array(std::string_view name) {
  for (RegisterArray& a : m_arrays)
    if (a.name() == name)
      return a;
  throw std::out_of_range(
      fmt::format("register bank '{}': no register named '{}'", this->name(), std::string(name)));
}

RegisterArray& RegisterBank::array(size_t spec_index) {
  if (spec_index >= m_arrays.size())
    throw std::out_of_range(fmt::format("register bank '{}': register index {} out of range ({})",
                                        name(), spec_index, m_arrays.size()));
  return m_arrays[spec_index];
}

Register* RegisterBank::find(uint64_t offset) const {
  if (offset % WORD != 0 || offset / WORD >= m_decode.size())
    return nullptr;
  return m_decode[offset / WORD];
}

void RegisterBank::reset() {
  for (auto& r : m_registers)
    r->reset();
}

Register* RegisterBank::decode(tlm::tlm_generic_payload& gp, bool debug) {
  const char* via = debug ? "transport_dbg" : "b_transport";
  const uint64_t addr = gp.get_address();
  Register* r = addr / WORD < m_decode.size() ? m_decode[addr / WORD] : nullptr;
  if (!r) {
    gp.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    log_warning(name(), "{} {} at offset 0x{:x}: no register there (TLM_ADDRESS_ERROR_RESPONSE)",
                via, command_name(gp), addr);
    return nullptr;
  }
  const unsigned len = gp.get_data_length();
  const bool burst_ok =
      debug ? len >= WORD && len % WORD == 0 : len == WORD && gp.get_streaming_width() >= WORD;
  if (addr % WORD != 0 || !burst_ok) {
    gp.set_response_status(tlm::TLM_BURST_ERROR_RESPONSE);
    log_warning(name(),
                "{} {} of {} bytes (streaming width {}) at offset 0x{:x} ({}): only aligned "
                "32-bit accesses (TLM_BURST_ERROR_RESPONSE)",
                via, command_name(gp), len, gp.get_streaming_width(), addr, r->name());
    return nullptr;
  }
  if (!gp.get_data_ptr()) {
    gp.set_response_status(tlm::TLM_GENERIC_ERROR_RESPONSE);
    log_warning(name(), "{} {} at offset 0x{:x} ({}): no data pointer (TLM_GENERIC_ERROR_RESPONSE)",
                via, command_name(gp), addr, r->name());
    return nullptr;
  }
  if (!all_bytes_enabled(gp)) {
    gp.set_response_status(tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
    log_warning(name(),
                "{} {} at offset 0x{:x} ({}): partial byte enables are not supported "
                "(TLM_BYTE_ENABLE_ERROR_RESPONSE)",
                via, command_name(gp), addr, r->name());
    return nullptr;
  }
  return r;
}

void RegisterBank::run_sync(sc_core::sc_time& delay) {
  if (m_sync) {
    m_sync(delay);
    return;
  }
  if (sc_core::sc_get_current_process_handle().proc_kind() == sc_core::SC_THREAD_PROC_) {
    sc_core::wait(delay);
    delay = sc_core::SC_ZERO_TIME;
  }
}

void RegisterBank::b_transport(tlm::tlm_generic_payload& gp, sc_core::sc_time& delay) {
  if (__builtin_expect(m_observer != nullptr, 0))
    observed_access(gp, delay);
  else
    access(gp, delay);
}

void RegisterBank::observed_access(tlm::tlm_generic_payload& gp, sc_core::sc_time& delay) {
  const sc_core::sc_time start = sc_core::sc_time_stamp() + delay;
  access(gp, delay);
  const uint64_t word = gp.get_address() / WORD;
  m_observer->on_access(*this, gp, start, word < m_decode.size() ? m_decode[word] : nullptr);
}

void RegisterBank::access(tlm::tlm_generic_payload& gp, sc_core::sc_time& delay) {
  delay += m_latency;
  Register* r = decode(gp, false);
  if (!r)
    return;
  uint32_t data = 0;
  if (gp.is_read()) {
    if (r->syncs_on_read())
      run_sync(delay);
    data = r->bus_read();
    std::memcpy(gp.get_data_ptr(), &data, WORD);
  } else if (gp.is_write()) {
    if (!r->is_writable()) {
      gp.set_response_status(tlm::TLM_COMMAND_ERROR_RESPONSE);
      log_warning(name(),
                  "b_transport write to read-only register {} at offset 0x{:x} "
                  "(TLM_COMMAND_ERROR_RESPONSE)",
                  r->name(), r->offset());
      return;
    }
    if (r->syncs_on_write())
      run_sync(delay);
    std::memcpy(&data, gp.get_data_ptr(), WORD);
    r->bus_write(data);
  }
  gp.set_dmi_allowed(false);
  gp.set_response_status(tlm::TLM_OK_RESPONSE);
}

unsigned int RegisterBank::transport_dbg(tlm::tlm_generic_payload& gp) {
  if (!decode(gp, true))
    return 0;
  const uint64_t addr = gp.get_address();
  const unsigned len = gp.get_data_length();
  unsigned done = 0;
  for (; done < len; done += WORD) {
    Register* r = find(addr + done);
    if (!r)
      break;
    uint32_t data = 0;
    if (gp.is_read()) {
      data = r->get();
      std::memcpy(gp.get_data_ptr() + done, &data, WORD);
    } else if (gp.is_write()) {
      std::memcpy(&data, gp.get_data_ptr() + done, WORD);
      r->set(data);
    }
  }
  gp.set_response_status(tlm::TLM_OK_RESPONSE);
  return done;
}

} // namespace vp
