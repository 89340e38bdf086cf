#pragma once
/// Stimulus for register-bank tests and rigs: an initiator on a real TLM socket that runs a
/// script in an SC_THREAD and records each access's response and annotated delay. No gtest
/// (bench/bench_simt uses it too); tests/tlm/register_test_harness.h adds checked accesses.

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>

#include <cstdint>
#include <cstring>
#include <functional>
#include <vector>

namespace vp_test {

class RegisterInitiator : public sc_core::sc_module {
public:
  tlm_utils::simple_initiator_socket<RegisterInitiator> out{"out"};
  /// Runs once at time 0 in the initiator's thread.
  std::function<void(RegisterInitiator&)> script;
  /// Delay annotated on every access when it is issued.
  sc_core::sc_time issue_delay = sc_core::SC_ZERO_TIME;
  /// Delay the target returned on the last access.
  sc_core::sc_time last_delay;
  tlm::tlm_response_status last_status = tlm::TLM_INCOMPLETE_RESPONSE;

  SC_HAS_PROCESS(RegisterInitiator);
  explicit RegisterInitiator(const sc_core::sc_module_name& name) : sc_core::sc_module(name) {
    SC_THREAD(run);
  }

  /// One b_transport of `len` bytes from/to `data`; returns the response. Waits for the
  /// returned delay so that accesses follow each other in simulated time.
  tlm::tlm_response_status access(tlm::tlm_command cmd, uint64_t addr, unsigned char* data,
                                  unsigned len, const std::vector<unsigned char>& byte_enables = {},
                                  unsigned streaming_width = 0) {
    tlm::tlm_generic_payload gp;
    gp.set_command(cmd);
    gp.set_address(addr);
    gp.set_data_ptr(data);
    gp.set_data_length(len);
    gp.set_streaming_width(streaming_width ? streaming_width : len);
    std::vector<unsigned char> be = byte_enables;
    if (!be.empty()) {
      gp.set_byte_enable_ptr(be.data());
      gp.set_byte_enable_length(static_cast<unsigned>(be.size()));
    }
    gp.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    sc_core::sc_time delay = issue_delay;
    out->b_transport(gp, delay);
    last_delay = delay;
    last_status = gp.get_response_status();
    wait(delay);
    return last_status;
  }

  tlm::tlm_response_status read(uint64_t addr, uint32_t& value) {
    unsigned char buf[4] = {};
    const auto status = access(tlm::TLM_READ_COMMAND, addr, buf, 4);
    std::memcpy(&value, buf, 4);
    return status;
  }
  tlm::tlm_response_status write(uint64_t addr, uint32_t value) {
    unsigned char buf[4];
    std::memcpy(buf, &value, 4);
    return access(tlm::TLM_WRITE_COMMAND, addr, buf, 4);
  }
  /// Debug access through transport_dbg; returns the bytes transferred.
  unsigned debug(tlm::tlm_command cmd, uint64_t addr, unsigned char* data, unsigned len,
                 tlm::tlm_response_status* status = nullptr) {
    tlm::tlm_generic_payload gp;
    gp.set_command(cmd);
    gp.set_address(addr);
    gp.set_data_ptr(data);
    gp.set_data_length(len);
    gp.set_streaming_width(len);
    const unsigned n = out->transport_dbg(gp);
    if (status)
      *status = gp.get_response_status();
    return n;
  }

private:
  void run() {
    if (script)
      script(*this);
  }
};

} // namespace vp_test
