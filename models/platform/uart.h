#pragma once
/// Host console UART, transmit only (models/platform/uart.rdl, docs/registers/uart.md). A byte
/// written to TXDATA is sent at the writer's simulated time (the write synchronises) and goes,
/// one line at a time, to the console (stdout unless `uart.echo_stdout` is false), to vp::Log
/// at info level (one log line per output line, component = module name) and, byte for byte,
/// to the file `uart.log` names. Transmission is instant: STATUS.TX_READY is always 1, so
/// STATUS reads do not synchronise. An unfinished last line is written by flush(), at the end
/// of the simulation and at destruction. output() keeps everything sent, for tests and tools.

#include "tlm/config.h"
#include "tlm/device.h"
#include "tlm/output_file.h"
#include "tlm/register_bank.h"
#include "tlm/stats.h"

#include <systemc>

#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace platform {

struct UartParams {
  bool echo_stdout = true;       ///< write lines to `console`
  std::string log_path;          ///< raw output file; empty: none
  uint32_t register_latency = 1; ///< cycles per register access
  sc_core::sc_time cycle = sc_core::sc_time(1, sc_core::SC_NS);
  std::FILE* console = stdout; ///< not a config key: tests pass a temporary file

  /// Declares and reads the uart.* keys; `cycle` is the platform clock.
  static UartParams from_config(vp::Config& config, const sc_core::sc_time& cycle);
};

class Uart : public vp::Device {
public:
  /// Called with each byte sent, at its simulated time.
  using TransmitListener = std::function<void(uint8_t byte)>;

private:
  UartParams m_params;
  std::string m_output; ///< every byte sent
  std::string m_line;   ///< bytes of the unfinished line
  vp::OutputFile m_log; ///< `uart.log`, or null
  std::vector<TransmitListener> m_listeners;

  vp::Counter* m_stat_bytes;
  vp::Counter* m_stat_lines;

  void write_txdata(uint32_t old_value, uint32_t new_value);
  void emit_line(bool complete);
  void end_of_simulation() override;

public:
  /// Throws vp::ConfigError naming `uart.log` and the path if the log file cannot be created.
  /// Stats go under `stats_parent` as a child named like the module, else into an own root.
  Uart(const sc_core::sc_module_name& name, const UartParams& params,
       vp::StatGroup* stats_parent = nullptr);
  ~Uart() override;

  /// Sends one byte as a TXDATA write does (no bus timing).
  void transmit(uint8_t byte);
  /// Writes the unfinished line to the console and the log, and flushes both files.
  void flush();
  void on_transmit(TransmitListener listener);

  /// Every byte sent since construction or reset().
  const std::string& output() const { return m_output; }
  const UartParams& params() const { return m_params; }

  /// Power-on state: registers to reset values; the unfinished line is flushed first and
  /// output() is cleared. Stats and the log file are kept.
  void reset();
};

} // namespace platform
