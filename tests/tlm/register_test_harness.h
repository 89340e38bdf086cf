#pragma once
/// Register-bank tests' accesses that must succeed, checked with gtest, through the register
/// initiator of tests/support/register_initiator.h.

#include "tests/support/register_initiator.h"

#include <gtest/gtest.h>

#include <cstdint>

namespace vp_test {

/// Read expected to succeed (a test failure otherwise); returns the value.
inline uint32_t read_ok(RegisterInitiator& initiator, uint64_t addr) {
  uint32_t value = 0xdeadbeef;
  EXPECT_EQ(initiator.read(addr, value), tlm::TLM_OK_RESPONSE) << "read at 0x" << std::hex << addr;
  return value;
}

/// Write expected to succeed (a test failure otherwise).
inline void write_ok(RegisterInitiator& initiator, uint64_t addr, uint32_t value) {
  EXPECT_EQ(initiator.write(addr, value), tlm::TLM_OK_RESPONSE)
      << "write at 0x" << std::hex << addr;
}

} // namespace vp_test
