/// Uart on a real socket in simulated time: reset values, access rules, output to the console,
/// the log file, vp::Log and output(), config keys, and the bank's error responses.

#include "models/platform/generated/uart_regs.h"
#include "models/platform/uart.h"
#include "tests/tlm/register_test_harness.h"
#include "tlm/log.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace rdl = platform::uart_regs;
using sc_core::SC_NS;
using sc_core::sc_time;

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

/// Everything written to `f` so far.
std::string contents(std::FILE* f) {
  std::fflush(f);
  const long end = std::ftell(f);
  std::string text(static_cast<size_t>(end), '\0');
  std::rewind(f);
  const size_t n = std::fread(text.data(), 1, text.size(), f);
  text.resize(n);
  std::fseek(f, 0, SEEK_END);
  return text;
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string test_file(const std::string& name) {
  return std::string(GRUG_BINARY_DIR) + "/tests/platform/" + name;
}

uint64_t count(vp::LogLevel level) {
  return vp::Log::get().count(level);
}

TEST(Uart, ResetValuesAndAccessRules) {
  File console(std::tmpfile());
  ASSERT_TRUE(console);
  platform::UartParams p;
  p.console = console.get();
  platform::Uart uart("uart", p);
  vp_test::RegisterInitiator cpu("cpu");
  cpu.out.bind(uart.in);
  cpu.script = [&](vp_test::RegisterInitiator& c) {
    EXPECT_EQ(read_ok(c, rdl::STATUS_OFFSET), rdl::STATUS_TX_READY_MASK);
    EXPECT_EQ(read_ok(c, rdl::TXDATA_OFFSET), 0u);
    // STATUS is read-only.
    const uint64_t before = count(vp::LogLevel::WARNING);
    EXPECT_EQ(c.write(rdl::STATUS_OFFSET, 0), tlm::TLM_COMMAND_ERROR_RESPONSE);
    EXPECT_EQ(count(vp::LogLevel::WARNING), before + 1);
    EXPECT_EQ(read_ok(c, rdl::STATUS_OFFSET), rdl::STATUS_TX_READY_MASK);
    // TXDATA is write-only: it sends and reads as 0; STATUS stays ready (instant transmit).
    write_ok(c, rdl::TXDATA_OFFSET, 'A');
    EXPECT_EQ(read_ok(c, rdl::TXDATA_OFFSET), 0u);
    EXPECT_EQ(read_ok(c, rdl::STATUS_OFFSET), rdl::STATUS_TX_READY_MASK);
  };
  sc_core::sc_start(sc_time(1, sc_core::SC_US));
  EXPECT_EQ(uart.output(), "A");
}

TEST(Uart, OutputReachesConsoleLogFileSimulatorLogAndMemory) {
  File console(std::tmpfile());
  ASSERT_TRUE(console);
  platform::UartParams p;
  p.console = console.get();
  p.log_path = test_file("uart_output_test.log");
  platform::Uart uart("uart", p);
  vp_test::RegisterInitiator cpu("cpu");
  cpu.out.bind(uart.in);
  const uint64_t info_before = count(vp::LogLevel::INFO);
  std::string console_after_first_line;
  cpu.script = [&](vp_test::RegisterInitiator& c) {
    // Bits 31:8 are ignored.
    write_ok(c, rdl::TXDATA_OFFSET, 0xabcdef00u | 'H');
    write_ok(c, rdl::TXDATA_OFFSET, 'i');
    EXPECT_EQ(contents(console.get()), ""); // line-buffered
    write_ok(c, rdl::TXDATA_OFFSET, '\n');
    console_after_first_line = contents(console.get());
    for (char ch : std::string("ok"))
      write_ok(c, rdl::TXDATA_OFFSET, static_cast<uint8_t>(ch));
  };
  sc_core::sc_start(sc_time(1, sc_core::SC_US));
  EXPECT_EQ(console_after_first_line, "Hi\n");
  EXPECT_EQ(uart.output(), "Hi\nok");
  EXPECT_EQ(contents(console.get()), "Hi\n"); // "ok" waits for its newline or the end
  EXPECT_EQ(count(vp::LogLevel::INFO), info_before + 1);
  uart.flush();
  EXPECT_EQ(contents(console.get()), "Hi\nok");
  EXPECT_EQ(file_text(p.log_path), "Hi\nok");
  EXPECT_EQ(count(vp::LogLevel::INFO), info_before + 2);
  uart.flush(); // nothing left: no second copy
  EXPECT_EQ(contents(console.get()), "Hi\nok");

  const auto stats = uart.stats().to_json();
  EXPECT_EQ(stats.at("uart.bytes").at("value"), 5);
  EXPECT_EQ(stats.at("uart.lines").at("value"), 1);
}

TEST(Uart, UnfinishedLineIsWrittenAtTheEndOfTheSimulation) {
  File console(std::tmpfile());
  ASSERT_TRUE(console);
  platform::UartParams p;
  p.console = console.get();
  platform::Uart uart("uart", p);
  vp_test::RegisterInitiator cpu("cpu");
  cpu.out.bind(uart.in);
  cpu.script = [&](vp_test::RegisterInitiator& c) {
    for (char ch : std::string("done"))
      write_ok(c, rdl::TXDATA_OFFSET, static_cast<uint8_t>(ch));
    sc_core::sc_stop();
  };
  sc_core::sc_start();
  EXPECT_EQ(contents(console.get()), "done");
}

TEST(Uart, BytesAreSentAtTheWritersSimulatedTime) {
  platform::UartParams p;
  p.echo_stdout = false;
  platform::Uart uart("uart", p);
  vp_test::RegisterInitiator cpu("cpu");
  cpu.out.bind(uart.in);
  std::vector<std::pair<uint8_t, sc_time>> sent;
  uart.on_transmit([&](uint8_t b) { sent.emplace_back(b, sc_core::sc_time_stamp()); });
  cpu.script = [&](vp_test::RegisterInitiator& c) {
    sc_core::wait(sc_time(10, SC_NS));
    c.issue_delay = sc_time(30, SC_NS); // a loosely timed writer ahead of the kernel
    write_ok(c, rdl::TXDATA_OFFSET, 'x');
    EXPECT_EQ(c.last_delay, sc_core::SC_ZERO_TIME); // the write synchronised
    c.issue_delay = sc_core::SC_ZERO_TIME;
    write_ok(c, rdl::TXDATA_OFFSET, 'y');
  };
  sc_core::sc_start(sc_time(1, sc_core::SC_US));
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(sent[0].first, 'x');
  EXPECT_EQ(sent[0].second, sc_time(41, SC_NS)); // 10 + 30 + 1 cycle of access latency
  EXPECT_EQ(sent[1].first, 'y');
  EXPECT_EQ(sent[1].second, sc_time(42, SC_NS));
}

TEST(Uart, EchoOffKeepsTheConsoleQuiet) {
  File console(std::tmpfile());
  ASSERT_TRUE(console);
  vp::Config config;
  config.set_from_string("uart.echo_stdout=false");
  config.set_from_string("uart.log=" + test_file("uart_echo_off_test.log"));
  config.set_from_string("uart.register_latency=3");
  platform::UartParams p = platform::UartParams::from_config(config, sc_time(1, SC_NS));
  EXPECT_NO_THROW(config.check_unused());
  EXPECT_FALSE(p.echo_stdout);
  EXPECT_EQ(p.register_latency, 3u);
  p.console = console.get();
  {
    platform::Uart uart("uart", p);
    EXPECT_EQ(uart.regs.access_latency(), sc_time(3, SC_NS));
    vp_test::RegisterInitiator cpu("cpu");
    cpu.out.bind(uart.in);
    cpu.script = [&](vp_test::RegisterInitiator& c) {
      for (char ch : std::string("quiet\nend"))
        write_ok(c, rdl::TXDATA_OFFSET, static_cast<uint8_t>(ch));
    };
    sc_core::sc_start(sc_time(1, sc_core::SC_US));
    EXPECT_EQ(uart.output(), "quiet\nend");
  } // destruction flushes the log file
  EXPECT_EQ(contents(console.get()), "");
  EXPECT_EQ(file_text(p.log_path), "quiet\nend");
}

TEST(Uart, UncreatableLogFileIsAConfigErrorNamingTheKey) {
  platform::UartParams p;
  p.log_path = test_file("no-such-directory/uart.log");
  try {
    platform::Uart uart("uart", p);
    FAIL() << "expected vp::ConfigError";
  } catch (const vp::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("uart.log"), std::string::npos) << what;
    EXPECT_NE(what.find("no-such-directory"), std::string::npos) << what;
  }
  vp::Config config;
  config.set_from_string("uart.echo_stdout=maybe");
  EXPECT_THROW(platform::UartParams::from_config(config, sc_time(1, SC_NS)), vp::ConfigError);
}

TEST(Uart, BadAccessesAreAnsweredByTheBankAndSendNothing) {
  platform::UartParams p;
  p.echo_stdout = false;
  platform::Uart uart("uart", p);
  vp_test::RegisterInitiator cpu("cpu");
  cpu.out.bind(uart.in);
  cpu.script = [&](vp_test::RegisterInitiator& c) {
    const uint64_t before = count(vp::LogLevel::WARNING);
    EXPECT_EQ(c.write(0x8, 'a'), tlm::TLM_ADDRESS_ERROR_RESPONSE);
    EXPECT_EQ(c.write(0xffc, 'a'), tlm::TLM_ADDRESS_ERROR_RESPONSE);
    unsigned char byte = 'b';
    EXPECT_EQ(c.access(tlm::TLM_WRITE_COMMAND, rdl::TXDATA_OFFSET, &byte, 1),
              tlm::TLM_BURST_ERROR_RESPONSE);
    unsigned char word[4] = {'c', 0, 0, 0};
    EXPECT_EQ(c.access(tlm::TLM_WRITE_COMMAND, rdl::TXDATA_OFFSET + 1, word, 4),
              tlm::TLM_BURST_ERROR_RESPONSE);
    EXPECT_EQ(c.access(tlm::TLM_WRITE_COMMAND, rdl::TXDATA_OFFSET, word, 4, {0xff, 0, 0, 0}),
              tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
    EXPECT_EQ(count(vp::LogLevel::WARNING), before + 5);
  };
  sc_core::sc_start(sc_time(1, sc_core::SC_US));
  EXPECT_EQ(uart.output(), "");
  EXPECT_EQ(uart.stats().to_json().at("uart.bytes").at("value"), 0);
}

} // namespace
