#include "models/host/mini_soc.h"

#include "tlm/log.h"

#include <cstring>
#include <new>

namespace host {

MiniSoc::MiniSoc(const sc_core::sc_module_name& name, uint64_t dram_size, std::FILE* out)
    : sc_module(name), m_dram_size(dram_size),
      m_dram(static_cast<uint8_t*>(std::calloc(dram_size, 1))), m_out(out), socket("socket") {
  if (!m_dram)
    throw std::bad_alloc();
  socket.register_b_transport(this, &MiniSoc::b_transport);
  socket.register_transport_dbg(this, &MiniSoc::transport_dbg);
  socket.register_get_direct_mem_ptr(this, &MiniSoc::get_direct_mem_ptr);
}

MiniSoc::~MiniSoc() {
  if (!m_line.empty())
    vp::log_info("uart", "{}", m_line);
}

bool MiniSoc::in_dram(uint64_t addr, uint64_t size) const {
  return addr >= DRAM_BASE && addr - DRAM_BASE + size <= m_dram_size;
}

void MiniSoc::uart_put(char c) {
  std::fputc(c, m_out);
  m_uart_text += c;
  if (c == '\n') {
    std::fflush(m_out);
    vp::log_info("uart", "{}", m_line);
    m_line.clear();
  } else {
    m_line += c;
  }
}

void MiniSoc::mmio(tlm::tlm_generic_payload& tx) {
  const uint64_t a = tx.get_address();
  const unsigned len = tx.get_data_length();
  uint8_t* p = tx.get_data_ptr();
  uint32_t v = 0;
  if (len > 4 || tx.get_byte_enable_ptr()) {
    tx.set_response_status(tlm::TLM_BURST_ERROR_RESPONSE);
    return;
  }
  if (tx.is_write())
    std::memcpy(&v, p, len);
  if (a == SIM_CONTROL_BASE + 4 && tx.is_write()) {
    if (on_exit)
      on_exit(static_cast<int>(v));
  } else if (a == SIM_CONTROL_BASE && tx.is_read()) {
    v = 0x53494d43u; // 'SIMC'
    std::memcpy(p, &v, len);
  } else if (a == UART_BASE && tx.is_write()) {
    uart_put(static_cast<char>(v & 0xff));
  } else if (a == UART_BASE + 4 && tx.is_read()) {
    v = 1;
    std::memcpy(p, &v, len);
  } else if ((a >= SIM_CONTROL_BASE && a < SIM_CONTROL_BASE + MMIO_SIZE) ||
             (a >= UART_BASE && a < UART_BASE + MMIO_SIZE)) {
    vp::log_warning(name(), "{} of {} bytes at unmapped register 0x{:08x}",
                    tx.is_write() ? "write" : "read", len, a);
    tx.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    return;
  } else {
    tx.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    return;
  }
  tx.set_response_status(tlm::TLM_OK_RESPONSE);
}

void MiniSoc::b_transport(tlm::tlm_generic_payload& tx, sc_core::sc_time&) {
  const uint64_t a = tx.get_address();
  const unsigned len = tx.get_data_length();
  if (in_dram(a, len)) {
    if (tx.get_byte_enable_ptr()) {
      tx.set_response_status(tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
      return;
    }
    uint8_t* mem = m_dram.get() + (a - DRAM_BASE);
    if (tx.is_write())
      std::memcpy(mem, tx.get_data_ptr(), len);
    else
      std::memcpy(tx.get_data_ptr(), mem, len);
    tx.set_dmi_allowed(true);
    tx.set_response_status(tlm::TLM_OK_RESPONSE);
    return;
  }
  mmio(tx);
}

unsigned MiniSoc::transport_dbg(tlm::tlm_generic_payload& tx) {
  const uint64_t a = tx.get_address();
  const unsigned len = tx.get_data_length();
  if (!in_dram(a, len))
    return 0;
  uint8_t* mem = m_dram.get() + (a - DRAM_BASE);
  if (tx.is_write())
    std::memcpy(mem, tx.get_data_ptr(), len);
  else
    std::memcpy(tx.get_data_ptr(), mem, len);
  tx.set_response_status(tlm::TLM_OK_RESPONSE);
  return len;
}

bool MiniSoc::get_direct_mem_ptr(tlm::tlm_generic_payload& tx, tlm::tlm_dmi& dmi) {
  if (!in_dram(tx.get_address(), 1))
    return false;
  dmi.set_dmi_ptr(m_dram.get());
  dmi.set_start_address(DRAM_BASE);
  dmi.set_end_address(DRAM_BASE + m_dram_size - 1);
  dmi.allow_read_write();
  dmi.set_read_latency(sc_core::SC_ZERO_TIME);
  dmi.set_write_latency(sc_core::SC_ZERO_TIME);
  return true;
}

} // namespace host
