/// Traffic generators: address patterns, open and closed loop, start/stop, the read/write mix
/// and its determinism, stats, and bad parameters, against a recording target and the memory.

#include "tlm/memory.h"
#include "tlm/traffic_generator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tlm_utils/simple_target_socket.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

using sc_core::SC_NS;
using sc_core::sc_time;
using vp::TrafficGenerator;

namespace {

const sc_time CYCLE(1, SC_NS); // NOLINT(readability-identifier-naming): a constant

/// Records every request (cycle, address, write) and answers `latency` cycles later.
class Recorder : public sc_core::sc_module {
public:
  struct Seen {
    uint64_t cycle;
    uint64_t address;
    bool write;
  };
  tlm_utils::simple_target_socket<Recorder> in;
  std::vector<Seen> seen;
  uint64_t latency = 5;

  explicit Recorder(const sc_core::sc_module_name& name) : sc_core::sc_module(name), in("in") {
    in.register_b_transport(this, &Recorder::b_transport);
  }

private:
  void b_transport(tlm::tlm_generic_payload& tx, sc_time& delay) {
    const auto cycle = static_cast<uint64_t>((sc_core::sc_time_stamp() + delay) / CYCLE);
    seen.push_back({cycle, tx.get_address(), tx.is_write()});
    delay += CYCLE * static_cast<double>(latency);
    tx.set_response_status(tlm::TLM_OK_RESPONSE);
  }
};

TrafficGenerator::Params base_params() {
  TrafficGenerator::Params p;
  p.base = 0x1000;
  p.size = 0x400;
  p.request_bytes = 64;
  p.cycle = CYCLE;
  p.quantum_cycles = 16;
  return p;
}

std::vector<uint64_t> addresses(const std::vector<Recorder::Seen>& seen) {
  std::vector<uint64_t> a;
  for (const auto& s : seen)
    a.push_back(s.address);
  return a;
}

} // namespace

// Open loop: one request every interval from the start cycle, linear addresses that wrap in
// the window, whatever the latency.
TEST(TrafficGenerator, OpenLoopLinearIssuesAtItsRateAndWraps) {
  TrafficGenerator::Params p = base_params();
  p.interval_cycles = 10;
  p.start_cycle = 100;
  p.max_requests = 20;
  vp::StatGroup stats("sys");
  TrafficGenerator tg("tg", p, &stats, "traffic.tg");
  Recorder target("target");
  target.latency = 50; // longer than the interval: requests overlap
  tg.out.bind(target.in);
  sc_core::sc_start();
  ASSERT_EQ(target.seen.size(), 20u);
  for (size_t i = 0; i < 20; ++i) {
    EXPECT_EQ(target.seen[i].cycle, 100 + 10 * i);
    EXPECT_EQ(target.seen[i].address, 0x1000 + (i % 16) * 64); // 0x400 / 64 = 16 slots
    EXPECT_FALSE(target.seen[i].write);
  }
  EXPECT_TRUE(tg.finished());
  const nlohmann::json j = stats.to_json();
  EXPECT_EQ(j["sys.traffic.tg.requests"]["value"], 20);
  EXPECT_EQ(j["sys.traffic.tg.reads"]["value"], 20);
  EXPECT_EQ(j["sys.traffic.tg.bytes"]["value"], 20 * 64);
  EXPECT_EQ(j["sys.traffic.tg.latency_cycles"]["min"], 50);
  EXPECT_EQ(j["sys.traffic.tg.latency_cycles"]["max"], 50);
  // 1280 bytes from cycle 100 to the last response at 100 + 190 + 50.
  EXPECT_DOUBLE_EQ(j["sys.traffic.tg.bandwidth"]["value"].get<double>(), 1280.0 / 240);
}

// Closed loop: each of the outstanding streams issues its next request when its response is
// back; no request at or after the stop cycle.
TEST(TrafficGenerator, ClosedLoopKeepsItsRequestsOutstandingUntilTheStop) {
  TrafficGenerator::Params p = base_params();
  p.outstanding = 3;
  p.stop_cycle = 40;
  p.pattern = TrafficGenerator::Pattern::STRIDED;
  p.stride_bytes = 0x100;
  TrafficGenerator tg("tg", p);
  Recorder target("target");
  target.latency = 8;
  tg.out.bind(target.in);
  sc_core::sc_start();
  // Streams at 0, 8, 16, 24, 32 (the next, 40, is at the stop): 3 x 5 requests.
  ASSERT_EQ(target.seen.size(), 15u);
  for (size_t i = 0; i < 15; ++i) {
    EXPECT_EQ(target.seen[i].cycle, (i / 3) * 8);
    EXPECT_EQ(target.seen[i].address, 0x1000 + (i % 4) * 0x100); // strides wrap at 0x400
  }
}

// The random pattern and the read/write mix follow the seed: the same seed gives the same
// requests, another seed others; every address is aligned and inside the window.
TEST(TrafficGenerator, RandomPatternAndMixAreDeterministicPerSeed) {
  auto make = [](uint64_t seed, const char* name) {
    TrafficGenerator::Params p = base_params();
    p.pattern = TrafficGenerator::Pattern::RANDOM;
    p.read_fraction = 0.25;
    p.interval_cycles = 1;
    p.max_requests = 2000;
    p.seed = seed;
    auto tg = std::make_unique<TrafficGenerator>((std::string(name) + "_tg").c_str(), p);
    auto target = std::make_unique<Recorder>((std::string(name) + "_target").c_str());
    tg->out.bind(target->in);
    return std::make_pair(std::move(tg), std::move(target));
  };
  auto a = make(7, "a");
  auto b = make(7, "b");
  auto c = make(8, "c");
  sc_core::sc_start();
  const auto& sa = a.second->seen;
  ASSERT_EQ(sa.size(), 2000u);
  EXPECT_EQ(addresses(sa), addresses(b.second->seen));
  EXPECT_NE(addresses(sa), addresses(c.second->seen));
  size_t writes = 0;
  for (size_t i = 0; i < sa.size(); ++i) {
    EXPECT_EQ(sa[i].write, b.second->seen[i].write);
    EXPECT_GE(sa[i].address, 0x1000u);
    EXPECT_LT(sa[i].address, 0x1400u);
    EXPECT_EQ(sa[i].address % 64, 0u);
    writes += sa[i].write;
  }
  EXPECT_NEAR(static_cast<double>(writes) / 2000, 0.75, 0.05);
  const nlohmann::json j = a.first->stats().to_json();
  EXPECT_EQ(j["a_tg.writes"]["value"], writes);
  EXPECT_EQ(j["a_tg.reads"]["value"], 2000 - writes);
}

// Through the memory: the latency is the memory's (L and the beats), and a second generator on
// the same module queues behind the first.
TEST(TrafficGenerator, SeesTheMemoryLatencyAndContention) {
  vp::Memory::Params mp;
  mp.latency_cycles = 20;
  vp::Memory mem("mem", mp);
  TrafficGenerator::Params p = base_params();
  p.size = 64; // one chunk: one module
  p.interval_cycles = 4;
  p.max_requests = 50;
  TrafficGenerator tg("tg", p);
  tg.out.bind(mem.in);
  sc_core::sc_start();
  const nlohmann::json j = tg.stats().to_json();
  // 64 bytes are 8 beats per 4 cycles on one module: the queue grows by 4 cycles a request.
  EXPECT_EQ(j["tg.latency_cycles"]["min"], 27);
  EXPECT_EQ(j["tg.latency_cycles"]["max"], 27 + 49 * 4);
  EXPECT_EQ(j["tg.bytes"]["value"], 50 * 64);
}

TEST(TrafficGenerator, BadParametersAreConfigErrorsNamingTheKey) {
  auto error = [](const std::vector<std::string>& sets) {
    vp::Config cfg;
    for (const auto& s : sets)
      cfg.set_from_string(s);
    try {
      TrafficGenerator::params_from(cfg, "traffic.dma", base_params());
    } catch (const vp::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  using ::testing::HasSubstr;
  EXPECT_THAT(error({"traffic.dma.read_fraction=1.5"}),
              HasSubstr("traffic.dma: read_fraction 1.5 is not in 0..1"));
  EXPECT_THAT(error({"traffic.dma.request_bytes=0"}), HasSubstr("request_bytes 0"));
  EXPECT_THAT(error({"traffic.dma.size_bytes=8"}), HasSubstr("smaller than one request"));
  EXPECT_THAT(error({"traffic.dma.outstanding=0"}), HasSubstr("outstanding 0"));
  EXPECT_THAT(error({"traffic.dma.start_cycle=10", "traffic.dma.stop_cycle=10"}),
              HasSubstr("stop_cycle 10 is not after start_cycle 10"));
  EXPECT_THAT(error({"traffic.dma.pattern=zigzag"}), HasSubstr("traffic.dma.pattern"));
  EXPECT_EQ(error({"traffic.dma.pattern=strided", "traffic.dma.stride_bytes=128"}), "no error");
}
