#pragma once
/// Test stimulus: an LT initiator that issues a fixed list of requests, each at its own issue
/// cycle (open loop, like a pipelined master with requests in flight), with temporal
/// decoupling: it waits only when the next issue time is a whole quantum ahead of SystemC
/// time. quantum = 1 cycle gives strict time order across initiators.

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

namespace vp_test {

struct Request {
  uint64_t issue; ///< cycle
  uint64_t address;
  uint32_t size;
  bool write;
  uint64_t done = 0; ///< cycle at which the response is back (filled in)
  tlm::tlm_response_status status = tlm::TLM_INCOMPLETE_RESPONSE;
};

class StreamInitiator : public sc_core::sc_module {
public:
  tlm_utils::simple_initiator_socket<StreamInitiator> out;
  std::vector<Request> requests;

  StreamInitiator(const sc_core::sc_module_name& name, uint64_t quantum_cycles,
                  const sc_core::sc_time& cycle = sc_core::sc_time(1, sc_core::SC_NS))
      : sc_core::sc_module(name), out("out"), m_quantum(quantum_cycles), m_cycle(cycle) {
    SC_HAS_PROCESS(StreamInitiator);
    SC_THREAD(run);
  }

private:
  void run() {
    std::vector<unsigned char> data(4096, 0xA5);
    tlm::tlm_generic_payload tx;
    for (Request& r : requests) {
      const sc_core::sc_time at = m_cycle * static_cast<double>(r.issue);
      if (at - sc_core::sc_time_stamp() >= m_cycle * static_cast<double>(m_quantum))
        wait(at - sc_core::sc_time_stamp());
      sc_core::sc_time delay = at - sc_core::sc_time_stamp();
      tx.set_command(r.write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND);
      tx.set_address(r.address);
      tx.set_data_ptr(data.data());
      tx.set_data_length(r.size);
      tx.set_streaming_width(r.size);
      tx.set_byte_enable_ptr(nullptr);
      tx.set_dmi_allowed(false);
      tx.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
      out->b_transport(tx, delay);
      r.status = tx.get_response_status();
      r.done = static_cast<uint64_t>(std::llround((sc_core::sc_time_stamp() + delay) / m_cycle));
    }
  }

  uint64_t m_quantum;
  sc_core::sc_time m_cycle;
};

/// Test stimulus: a blocking LT initiator (like a core without caches): each request is issued
/// `think` cycles after the previous response, the local time offset is kept as a quantum
/// keeper does, and the thread waits once the offset reaches the quantum. Records, per
/// request, its issue and response cycles.
class BlockingInitiator : public sc_core::sc_module {
public:
  tlm_utils::simple_initiator_socket<BlockingInitiator> out;
  std::vector<Request> requests; ///< issue is filled in; the list gives address, size, write
  std::vector<uint32_t> think;   ///< cycles before each request (same length as requests)

  BlockingInitiator(const sc_core::sc_module_name& name, uint64_t quantum_cycles,
                    const sc_core::sc_time& cycle = sc_core::sc_time(1, sc_core::SC_NS))
      : sc_core::sc_module(name), out("out"), m_quantum(quantum_cycles), m_cycle(cycle) {
    SC_HAS_PROCESS(BlockingInitiator);
    SC_THREAD(run);
  }

private:
  void run() {
    std::vector<unsigned char> data(4096, 0x3C);
    tlm::tlm_generic_payload tx;
    const sc_core::sc_time quantum = m_cycle * static_cast<double>(m_quantum);
    sc_core::sc_time local = sc_core::SC_ZERO_TIME;
    for (size_t k = 0; k < requests.size(); ++k) {
      Request& r = requests[k];
      local += m_cycle * static_cast<double>(think[k]);
      if (local >= quantum) {
        wait(local);
        local = sc_core::SC_ZERO_TIME;
      }
      r.issue = static_cast<uint64_t>(std::llround((sc_core::sc_time_stamp() + local) / m_cycle));
      tx.set_command(r.write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND);
      tx.set_address(r.address);
      tx.set_data_ptr(data.data());
      tx.set_data_length(r.size);
      tx.set_streaming_width(r.size);
      tx.set_byte_enable_ptr(nullptr);
      tx.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
      out->b_transport(tx, local);
      r.status = tx.get_response_status();
      r.done = static_cast<uint64_t>(std::llround((sc_core::sc_time_stamp() + local) / m_cycle));
    }
    wait(local);
  }

  uint64_t m_quantum;
  sc_core::sc_time m_cycle;
};

/// Test stimulus: runs `script` in a thread with helpers for single accesses, debug accesses
/// and DMI on its socket, and records the DMI invalidations it receives.
class ScriptInitiator : public sc_core::sc_module {
public:
  tlm_utils::simple_initiator_socket<ScriptInitiator> out;
  std::function<void(ScriptInitiator&)> script;
  std::vector<std::pair<uint64_t, uint64_t>> invalidations;

  explicit ScriptInitiator(const sc_core::sc_module_name& name)
      : sc_core::sc_module(name), out("out") {
    out.register_invalidate_direct_mem_ptr(this, &ScriptInitiator::invalidate);
    SC_HAS_PROCESS(ScriptInitiator);
    SC_THREAD(run);
  }

  /// b_transport; `delay` is updated as the target annotates it.
  tlm::tlm_response_status access(bool write, uint64_t address, void* data, unsigned size,
                                  sc_core::sc_time& delay) {
    tlm::tlm_generic_payload tx;
    tx.set_command(write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND);
    tx.set_address(address);
    tx.set_data_ptr(static_cast<unsigned char*>(data));
    tx.set_data_length(size);
    tx.set_streaming_width(size);
    tx.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    out->b_transport(tx, delay);
    last_address_after = tx.get_address();
    last_dmi_hint = tx.is_dmi_allowed();
    return tx.get_response_status();
  }
  unsigned debug(bool write, uint64_t address, void* data, unsigned size) {
    tlm::tlm_generic_payload tx;
    tx.set_command(write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND);
    tx.set_address(address);
    tx.set_data_ptr(static_cast<unsigned char*>(data));
    tx.set_data_length(size);
    return out->transport_dbg(tx);
  }
  bool dmi(uint64_t address, tlm::tlm_dmi& dmi) {
    tlm::tlm_generic_payload tx;
    tx.set_command(tlm::TLM_READ_COMMAND);
    tx.set_address(address);
    return out->get_direct_mem_ptr(tx, dmi);
  }

  uint64_t last_address_after = 0;
  bool last_dmi_hint = false;

private:
  void run() {
    if (script)
      script(*this);
  }
  void invalidate(sc_dt::uint64 start, sc_dt::uint64 end) {
    invalidations.emplace_back(start, end);
  }
};

} // namespace vp_test
