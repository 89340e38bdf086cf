#include "models/platform/uart.h"

#include "models/platform/generated/uart_regs.h"
#include "tlm/log.h"

#include <fmt/format.h>

#include <string_view>
#include <utility>

namespace platform {

namespace rdl = uart_regs;

UartParams UartParams::from_config(vp::Config& config, const sc_core::sc_time& cycle) {
  UartParams p;
  p.cycle = cycle;
  p.echo_stdout = config.get<bool>("uart.echo_stdout", p.echo_stdout,
                                   "write the UART's output lines to the simulator's stdout");
  p.log_path = config.get<std::string>(
      "uart.log", p.log_path,
      "file that receives the UART's output byte for byte (empty: none; lines also go to the "
      "simulator log at info level)");
  p.register_latency =
      vp::Device::register_latency_key(config, "uart.register_latency", p.register_latency, "UART");
  return p;
}

Uart::Uart(const sc_core::sc_module_name& name, const UartParams& params,
           vp::StatGroup* stats_parent)
    : vp::Device(name, rdl::BLOCK, params.cycle, params.register_latency, stats_parent),
      m_params(params) {
  if (!m_params.log_path.empty())
    m_log = vp::open_output_file("uart.log", m_params.log_path, this->name());
  m_stat_bytes = &stats().counter("bytes", "bytes", "bytes written to TXDATA");
  m_stat_lines = &stats().counter("lines", "lines", "output lines completed by a newline");

  // Output order across devices follows simulated time.
  regs.reg(rdl::TXDATA_INDEX).sync_on_write().on_write(this, &Uart::write_txdata);
}

Uart::~Uart() {
  flush();
}

void Uart::write_txdata(uint32_t, uint32_t new_value) {
  transmit(static_cast<uint8_t>((new_value & rdl::TXDATA_DATA_MASK) >> rdl::TXDATA_DATA_LSB));
}

void Uart::transmit(uint8_t byte) {
  const char c = static_cast<char>(byte);
  ++*m_stat_bytes;
  m_output.push_back(c);
  if (m_log)
    std::fputc(byte, m_log.get());
  if (c == '\n') {
    ++*m_stat_lines;
    emit_line(true);
  } else {
    m_line.push_back(c);
  }
  for (const TransmitListener& listener : m_listeners)
    listener(byte);
}

void Uart::on_transmit(TransmitListener listener) {
  m_listeners.push_back(std::move(listener));
}

void Uart::emit_line(bool complete) {
  if (m_params.echo_stdout && m_params.console != nullptr) {
    std::fwrite(m_line.data(), 1, m_line.size(), m_params.console);
    if (complete)
      std::fputc('\n', m_params.console);
    std::fflush(m_params.console);
  }
  std::string_view text(m_line);
  if (!text.empty() && text.back() == '\r')
    text.remove_suffix(1);
  vp::log_info(name(), "{}", text);
  m_line.clear();
  if (m_log)
    std::fflush(m_log.get());
}

void Uart::flush() {
  if (!m_line.empty())
    emit_line(false);
  if (m_log)
    std::fflush(m_log.get());
}

void Uart::end_of_simulation() {
  flush();
}

void Uart::reset() {
  flush();
  regs.reset();
  m_output.clear();
}

} // namespace platform
