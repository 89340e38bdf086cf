#pragma once
/// A TLM-2.0 target holding the registers of one block, built from a RegisterBlockSpec.
/// Bus accesses are single aligned 32-bit words (all byte enables set or none given).
/// Errors answer and log exactly one vp::log_warning line, never abort:
///   no register at the offset                    -> TLM_ADDRESS_ERROR_RESPONSE
///   length != 4, streaming width < 4, misaligned -> TLM_BURST_ERROR_RESPONSE
///   partial byte enables                         -> TLM_BYTE_ENABLE_ERROR_RESPONSE
///   write to a register without writable fields  -> TLM_COMMAND_ERROR_RESPONSE
///   no data pointer                              -> TLM_GENERIC_ERROR_RESPONSE
/// Reads of write-only fields return 0. Every b_transport adds the bank's access latency.
/// An observer (vp::RegisterLog) sees every bus access, its response included; without one the
/// access path costs one predictable branch more.

#include "tlm/register.h"
#include "tlm/register_array.h"
#include "tlm/register_spec.h"

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_target_socket.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace vp {

class RegisterBank;

/// Sees every b_transport of the banks it observes, after the access.
class RegisterAccessObserver {
public:
  virtual ~RegisterAccessObserver() = default;
  /// `gp` as answered (response set; a read's data filled when OK); `start` is the access's
  /// simulated time (SystemC time plus the delay it arrived with); `reg` is the register at
  /// the accessed word, or nullptr.
  virtual void on_access(const RegisterBank& bank, const tlm::tlm_generic_payload& gp,
                         const sc_core::sc_time& start, const Register* reg) = 0;
};

class RegisterBank : public sc_core::sc_module {
public:
  /// Synchronises the caller to the access's time: e.g. `wait(delay); delay = SC_ZERO_TIME;`
  /// or set a quantum keeper to `delay` and sync it.
  using SyncFunction = std::function<void(sc_core::sc_time& delay)>;

private:
  const RegisterBlockSpec* m_block;
  std::vector<std::unique_ptr<Register>> m_registers;
  std::vector<RegisterArray> m_arrays; ///< one per RegisterSpec, in table order
  std::vector<Register*> m_decode;     ///< by word offset; nullptr where unmapped
  sc_core::sc_time m_latency;
  SyncFunction m_sync;
  RegisterAccessObserver* m_observer = nullptr;

  /// The addressed register, or nullptr after answering the error and logging one line.
  Register* decode(tlm::tlm_generic_payload& gp, bool debug);
  void run_sync(sc_core::sc_time& delay);
  void access(tlm::tlm_generic_payload& gp, sc_core::sc_time& delay);
  [[gnu::noinline]] void observed_access(tlm::tlm_generic_payload& gp, sc_core::sc_time& delay);

public:
  tlm_utils::simple_target_socket<RegisterBank> in;

  /// Throws std::invalid_argument naming the bank and the register on an inconsistent spec
  /// (misaligned or overlapping registers, fields outside 32 bits or overlapping, bad resets).
  RegisterBank(const sc_core::sc_module_name& name, const RegisterBlockSpec& block,
               const sc_core::sc_time& access_latency = sc_core::SC_ZERO_TIME);

  /// Lookup by name ("CTRL", "SCRATCH", element) or by table index; throws std::out_of_range
  /// naming the bank and the register.
  Register& reg(std::string_view name, uint32_t element = 0);
  Register& reg(size_t spec_index, uint32_t element = 0);
  RegisterArray& array(std::string_view name);
  RegisterArray& array(size_t spec_index);
  /// The register at byte `offset`, or nullptr.
  Register* find(uint64_t offset) const;
  size_t num_registers() const { return m_registers.size(); }
  const RegisterBlockSpec& block() const { return *m_block; }

  void set_access_latency(const sc_core::sc_time& latency) { m_latency = latency; }
  const sc_core::sc_time& access_latency() const { return m_latency; }
  /// Without one, a sync from an SC_THREAD waits for the delay and zeroes it.
  void set_sync(SyncFunction sync) { m_sync = std::move(sync); }

  /// `observer` sees every later bus access (nullptr: none).
  void set_observer(RegisterAccessObserver* observer) { m_observer = observer; }
  RegisterAccessObserver* observer() const { return m_observer; }

  /// Every register to its reset value; handlers are not called.
  void reset();

  void b_transport(tlm::tlm_generic_payload& gp, sc_core::sc_time& delay);
  /// Reads/writes whole aligned words of consecutive registers with no handlers and no access
  /// policy (write-only values read back, read-only ones are written). Returns bytes done.
  unsigned int transport_dbg(tlm::tlm_generic_payload& gp);
};

} // namespace vp
