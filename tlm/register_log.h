#pragma once
/// The register-access log (config keys log.registers, log.registers_file; docs/trace.md):
/// one text line per bus access of the register banks it observes, with the simulated time
/// (ns and cycle), the initiator (its vp::InitiatorTag, "?" without one), the block, the
/// register, read or write, the value with its fields decoded ("CTRL.ENABLE=1 CTRL.IRQ=0") and
/// the response ("OK" or the TLM error with its reason). With a trace, each access is also a
/// complete event on the block's track ("registers" / <block>) lasting the bank's latency.

#include "tlm/output_file.h"
#include "tlm/register_bank.h"

#include <systemc>
#include <tlm>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace vp {

class Trace;

class RegisterLog : public RegisterAccessObserver {
public:
  /// One access, as logged.
  struct Access {
    uint64_t time_ps = 0;
    uint64_t cycle = 0;
    std::string_view initiator; ///< "?" when the transaction named none
    std::string_view block;
    bool is_write = false;
    const Register* reg = nullptr; ///< nullptr: no register at the offset
    uint64_t offset = 0;           ///< within the block
    unsigned bytes = 4;
    bool has_value = false; ///< a write's data, or a read's answer when OK
    uint32_t value = 0;
    tlm::tlm_response_status response = tlm::TLM_OK_RESPONSE;
  };

  /// Writes to `path` (the value of config key `key`; a ConfigError naming both when it cannot
  /// be created); `cycle` converts times to cycles; `trace` (optional) gets the events too.
  RegisterLog(const std::string& key, const std::string& path, const sc_core::sc_time& cycle,
              Trace* trace = nullptr);
  RegisterLog(const RegisterLog&) = delete;
  RegisterLog& operator=(const RegisterLog&) = delete;

  /// The file the log goes to.
  const std::string& path() const { return m_path; }

  /// Logs every later bus access of `bank` as block `block`, mapped at bus address `base`.
  /// The bank keeps a plain pointer: the log must outlive the bank's accesses.
  void attach(RegisterBank& bank, std::string block, uint64_t base);

  void on_access(const RegisterBank& bank, const tlm::tlm_generic_payload& gp,
                 const sc_core::sc_time& start, const Register* reg) override;

  /// "1234.5 ns cycle 1234 host grug write CTRL@0x008 0x00000001 CTRL.ENABLE=1 ... OK".
  static std::string format_line(const Access& a);
  /// The fields of `reg` in `value`: "CTRL.ENABLE=1 CTRL.SOFT_RESET=0" (fields of up to 16
  /// bits in decimal, wider ones in hex); "" for a register whose one field is all 32 bits.
  static std::string format_fields(const Register& reg, uint32_t value);
  /// "OK", or the TLM response name with the register bank's reason for it.
  static std::string response_text(tlm::tlm_response_status status);

  uint64_t lines() const { return m_lines; }
  void flush();

private:
  std::string m_path;
  struct Block {
    const RegisterBank* bank;
    std::string name;
    uint64_t base;
    uint32_t track;
  };

  OutputFile m_file;
  uint64_t m_cycle_ps;
  Trace* m_trace;
  std::vector<Block> m_blocks;
  uint64_t m_lines = 0;
};

} // namespace vp
