/// Global memory: latency, bandwidth, contention, temporal decoupling, sparse backing, region
/// stats and DMI, all in simulated time with stimulus initiators on real sockets.

#include "tests/tlm/stream_initiator.h"
#include "tlm/log.h"
#include "tlm/memory.h"
#include "tlm/router.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

using sc_core::SC_NS;
using sc_core::sc_time;
using vp::Memory;
using vp::Router;
using vp_test::Request;
using vp_test::ScriptInitiator;
using vp_test::StreamInitiator;

namespace {

const sc_time CYCLE(1, SC_NS); // NOLINT(readability-identifier-naming): a constant

Memory::Params paper_memory(uint32_t latency = 20) {
  Memory::Params p;
  p.size = uint64_t{1} << 32;
  p.modules = 8;
  p.interleave_bytes = 64;
  p.bytes_per_cycle = 8;
  p.latency_cycles = latency;
  return p;
}

/// N stream initiators -> router -> memory. A wide crossbar router so that only the memory
/// limits bandwidth, or an untimed one so that the memory alone sets every delay.
template <typename Initiator>
struct SystemOf {
  vp::StatGroup stats{"sys"};
  Router bus;
  Memory mem;
  std::vector<std::unique_ptr<Initiator>> inits;

  SystemOf(const char* name, size_t n, uint64_t quantum, const Memory::Params& mp, bool timed_bus)
      : bus(fmt::format("{}_bus", name).c_str(), bus_params(timed_bus), &stats),
        mem(fmt::format("{}_mem", name).c_str(), mp, &stats) {
    bus.map("dram", 0, mp.size, mem.in);
    for (size_t i = 0; i < n; ++i) {
      inits.push_back(
          std::make_unique<Initiator>(fmt::format("{}_init{}", name, i).c_str(), quantum, CYCLE));
      inits.back()->out.bind(bus.initiator_socket(fmt::format("init{}", i)));
    }
  }
  static Router::Params bus_params(bool timed) {
    Router::Params p;
    p.width_bytes = 64;
    p.latency_cycles = 1;
    p.crossbar = true;
    p.timed = timed;
    return p;
  }
  /// Bytes moved / (last response - first issue), in bytes per cycle.
  double bandwidth() const {
    uint64_t bytes = 0, first = UINT64_MAX, last = 0;
    for (const auto& in : inits)
      for (const Request& r : in->requests) {
        EXPECT_EQ(r.status, tlm::TLM_OK_RESPONSE);
        bytes += r.size;
        first = std::min(first, r.issue);
        last = std::max(last, r.done);
      }
    return static_cast<double>(bytes) / static_cast<double>(last - first);
  }
};
using System = SystemOf<StreamInitiator>;

} // namespace

TEST(Memory, UnloadedAccessTakesExactlyTheConfiguredLatency) {
  Memory mem("mem", paper_memory(37));
  ScriptInitiator cpu("cpu");
  cpu.out.bind(mem.in);
  sc_time single, burst, later;
  cpu.script = [&](ScriptInitiator& c) {
    uint32_t word = 0;
    sc_time d = sc_core::SC_ZERO_TIME;
    EXPECT_EQ(c.access(false, 0x1000, &word, 4, d), tlm::TLM_OK_RESPONSE);
    single = d;
    sc_core::wait(1000, SC_NS);
    uint8_t line[64];
    d = sc_time(3, SC_NS); // annotated request time: 3 cycles ahead of SystemC time
    EXPECT_EQ(c.access(false, 0x2000, line, 64, d), tlm::TLM_OK_RESPONSE);
    burst = d;
    sc_core::wait(1000, SC_NS);
    d = sc_time(0.5, SC_NS); // mid-cycle request: served from the next cycle edge
    EXPECT_EQ(c.access(true, 0x3000, &word, 4, d), tlm::TLM_OK_RESPONSE);
    later = d;
  };
  sc_core::sc_start();
  EXPECT_EQ(single, CYCLE * 37);
  EXPECT_EQ(burst, CYCLE * (3 + 37 + 7)); // 8 beats of 8 bytes: 7 more cycles
  EXPECT_EQ(later, CYCLE * (1 + 37));
}

TEST(Memory, EightInitiatorsStreamingDisjointAddressesGet64BytesPerCycle) {
  // Each initiator streams 64-byte reads through its own 1 MiB window, one every 8 cycles
  // (its 8 bytes/cycle share); all start on module 0 together, so they collide in lockstep.
  System sys("s", 8, 64, paper_memory(), true);
  for (size_t i = 0; i < 8; ++i)
    for (uint64_t k = 0; k < 2048; ++k)
      sys.inits[i]->requests.push_back({k * 8, (i << 20) + k * 64, 64, k % 4 == 3});
  sc_core::sc_start();
  const double bw = sys.bandwidth();
  std::printf("delivered %.3f bytes/cycle\n", bw);
  EXPECT_LE(bw, 64.0);
  EXPECT_GE(bw, 64.0 * 0.98);
  for (size_t m = 0; m < 8; ++m)
    EXPECT_EQ(sys.mem.timeline(m).busy_cycles(), 8u * 2048 * 8 / 8);
}

TEST(Memory, AllInitiatorsHammeringOneModuleGetBBytesPerCycleInTotal) {
  // Every address maps to module 3 (stride = modules * interleave); offered load 8x capacity.
  System sys("s", 8, 64, paper_memory(), true);
  for (size_t i = 0; i < 8; ++i)
    for (uint64_t k = 0; k < 512; ++k)
      sys.inits[i]->requests.push_back(
          {k * 8, (i << 20) + 3 * 64 + k * uint64_t{512}, 64, i % 2 == 1});
  sc_core::sc_start();
  const double bw = sys.bandwidth();
  std::printf("delivered %.3f bytes/cycle\n", bw);
  EXPECT_LE(bw, 8.0);
  EXPECT_GE(bw, 8.0 * 0.98);
  for (size_t m = 0; m < 8; ++m)
    EXPECT_EQ(sys.mem.timeline(m).busy_cycles(), m == 3 ? 8u * 512 * 8 : 0u);
  const auto* util = dynamic_cast<const vp::Formula*>(sys.mem.stats().find("module3.utilisation"));
  ASSERT_NE(util, nullptr);
  EXPECT_GE(util->value(), 0.98);
  EXPECT_LE(util->value(), 1.0);
  const auto* queue =
      dynamic_cast<const vp::Histogram*>(sys.mem.stats().find("module3.queue_cycles"));
  ASSERT_NE(queue, nullptr);
  EXPECT_EQ(queue->count(), 8u * 512);
  EXPECT_GT(queue->mean(), 1000.0); // 8x oversubscribed: the queue builds up
}

TEST(Memory, OutOfOrderArrivalsStayWithinTheDocumentedBound) {
  // The same mixed load (sizes 4..128 bytes, random modules, reads and writes) through two
  // identical systems: one in strict time order (quantum 1 cycle), one temporally decoupled
  // (quantum Q: each initiator issues a whole quantum before the next runs). docs/timing.md:
  // every completion differs by at most (N-1) * (Q + n_max) cycles, and each module's busy
  // cycles (hence when it drains) are identical.
  constexpr size_t N = 4;
  constexpr uint64_t Q = 200;
  constexpr uint64_t N_MAX = 16; // 128 bytes in one module at 8 bytes/cycle
  System ref("ref", N, 1, paper_memory(), false);
  System td("td", N, Q, paper_memory(), false);
  std::mt19937_64 rng(2024);
  const uint32_t sizes[] = {4, 8, 16, 64, 128};
  for (size_t i = 0; i < N; ++i) {
    uint64_t t = rng() % 10;
    for (int k = 0; k < 1500; ++k) {
      const uint32_t size = sizes[rng() % 5];
      const uint64_t addr = (rng() % (1 << 20)) / size * size;
      const bool write = rng() % 3 == 0;
      ref.inits[i]->requests.push_back({t, addr, size, write});
      td.inits[i]->requests.push_back({t, addr, size, write});
      t += (size + 7) / 8 + rng() % 12; // at most one beat per cycle per initiator
    }
  }
  sc_core::sc_start();
  const double bound = (N - 1) * (Q + N_MAX);
  double max_diff = 0, sum_ref = 0, sum_td = 0;
  size_t count = 0;
  for (size_t i = 0; i < N; ++i)
    for (size_t k = 0; k < ref.inits[i]->requests.size(); ++k) {
      const Request& a = ref.inits[i]->requests[k];
      const Request& b = td.inits[i]->requests[k];
      ASSERT_EQ(a.status, tlm::TLM_OK_RESPONSE);
      ASSERT_EQ(b.status, tlm::TLM_OK_RESPONSE);
      max_diff = std::max(max_diff, std::fabs(double(a.done) - double(b.done)));
      sum_ref += double(a.done - a.issue);
      sum_td += double(b.done - b.issue);
      ++count;
    }
  const double mean_diff = std::fabs(sum_ref - sum_td) / double(count);
  std::printf("mean latency %.2f vs %.2f cycles, max |diff| %.0f, bound %.0f\n",
              sum_ref / double(count), sum_td / double(count), max_diff, bound);
  EXPECT_LE(max_diff, bound);
  EXPECT_LE(mean_diff, bound);
  EXPECT_GT(max_diff, 0.0) << "the decoupled run should reorder something";
  for (size_t m = 0; m < 8; ++m) {
    EXPECT_EQ(ref.mem.timeline(m).busy_cycles(), td.mem.timeline(m).busy_cycles());
    EXPECT_EQ(ref.mem.timeline(m).last_end(), td.mem.timeline(m).last_end()) << "module " << m;
    EXPECT_EQ(td.mem.timeline(m).filled_cycles(), 0u);
    EXPECT_EQ(td.mem.timeline(m).clamped(), 0u);
  }
}

TEST(Memory, DecoupledBlockingInitiatorsStayCloseToTimeOrder) {
  // 8 blocking initiators (one request in flight each, like cores without caches) through the
  // timed bus share 1 MiB on 2 modules (about 60 % utilised): quantum 1 cycle (the reference)
  // vs 100 and 1000 cycles. docs/timing.md quotes these figures and their tolerances.
  constexpr size_t N = 8;
  constexpr int REQUESTS = 2000;
  Memory::Params mp = paper_memory(20);
  mp.modules = 2;
  SystemOf<vp_test::BlockingInitiator> ref("ref", N, 1, mp, true);
  SystemOf<vp_test::BlockingInitiator> q100("q100", N, 100, mp, true);
  SystemOf<vp_test::BlockingInitiator> q1000("q1000", N, 1000, mp, true);
  std::mt19937_64 rng(99);
  const uint32_t sizes[] = {4, 4, 8, 16, 64, 128};
  for (size_t i = 0; i < N; ++i)
    for (int k = 0; k < REQUESTS; ++k) {
      const uint32_t size = sizes[rng() % 6];
      const Request r{0, (rng() % (1 << 20)) / size * size, size, rng() % 4 == 0};
      const auto think = static_cast<uint32_t>(rng() % 8);
      for (auto* s : {&ref, &q100, &q1000}) {
        s->inits[i]->requests.push_back(r);
        s->inits[i]->think.push_back(think);
      }
    }
  sc_core::sc_start();
  struct Error {
    double mean_latency;
    double worst_finish;
  };
  auto compare = [&](const SystemOf<vp_test::BlockingInitiator>& td) {
    double lat_ref = 0, lat_td = 0, worst = 0;
    for (size_t i = 0; i < N; ++i) {
      const auto& a = ref.inits[i]->requests;
      const auto& b = td.inits[i]->requests;
      for (size_t k = 0; k < a.size(); ++k) {
        EXPECT_EQ(b[k].status, tlm::TLM_OK_RESPONSE);
        lat_ref += double(a[k].done - a[k].issue);
        lat_td += double(b[k].done - b[k].issue);
      }
      const double fa = double(a.back().done), fb = double(b.back().done);
      worst = std::max(worst, std::fabs(fa - fb) / fa);
    }
    std::printf("mean latency %.2f vs %.2f cycles, ", lat_ref / (N * REQUESTS),
                lat_td / (N * REQUESTS));
    return Error{std::fabs(lat_td - lat_ref) / lat_ref, worst};
  };
  const Error e100 = compare(q100);
  std::printf("Q=100: mean latency error %.2f %%, worst finishing-time error %.2f %%\n",
              100 * e100.mean_latency, 100 * e100.worst_finish);
  const Error e1000 = compare(q1000);
  std::printf("Q=1000: mean latency error %.2f %%, worst finishing-time error %.2f %%\n",
              100 * e1000.mean_latency, 100 * e1000.worst_finish);
  EXPECT_LE(e100.mean_latency, 0.01);
  EXPECT_LE(e100.worst_finish, 0.03);
  EXPECT_LE(e1000.mean_latency, 0.03);
  EXPECT_LE(e1000.worst_finish, 0.15);
}

TEST(Memory, SparseBackingAllocatesOnlyTouchedPages) {
  Memory mem("mem", paper_memory());
  uint32_t word = 0;
  // Before sc_start: ASan loses track of the stack across SystemC's coroutine switches, and an
  // exception thrown after them would leave false "stack-use-after-scope" reports.
  EXPECT_THROW(mem.write(0xFFFF'FFFE, &word, 4), std::out_of_range);
  ScriptInitiator cpu("cpu");
  cpu.out.bind(mem.in);
  uint32_t far = 0, untouched = 1;
  cpu.script = [&](ScriptInitiator& c) {
    sc_time d;
    uint32_t v = 0xdeadbeef;
    EXPECT_EQ(c.access(true, 0x10, &v, 4, d), tlm::TLM_OK_RESPONSE);
    v = 0x12345678;
    EXPECT_EQ(c.access(true, 0xFFFF'FFF0, &v, 4, d), tlm::TLM_OK_RESPONSE);
    EXPECT_EQ(c.access(false, 0xFFFF'FFF0, &far, 4, d), tlm::TLM_OK_RESPONSE);
    EXPECT_EQ(c.access(false, 0x8000'0000, &untouched, 4, d), tlm::TLM_OK_RESPONSE);
  };
  sc_core::sc_start();
  EXPECT_EQ(far, 0x12345678u);
  EXPECT_EQ(untouched, 0u);
  EXPECT_EQ(mem.pages_allocated(), 2u);
  uint32_t low = 0;
  mem.read(0x10, &low, 4);
  EXPECT_EQ(low, 0xdeadbeefu);
  EXPECT_EQ(mem.pages_allocated(), 2u);
}

// Zeros written to untouched pages (a loader's zero-filled segment) allocate nothing; written
// to an allocated page they overwrite it; one non-zero byte allocates its page.
TEST(Memory, ZerosIntoUntouchedPagesAllocateNothing) {
  Memory mem("mem", paper_memory());
  const std::vector<uint8_t> zeros(3 * Memory::PAGE_SIZE + 100, 0);
  mem.write(0x1234, zeros.data(), zeros.size());
  EXPECT_EQ(mem.pages_allocated(), 0u);
  std::vector<uint8_t> mixed = zeros;
  mixed[Memory::PAGE_SIZE + 7] = 0x5a; // in the second page
  mem.write(0x40000000, mixed.data(), mixed.size());
  EXPECT_EQ(mem.pages_allocated(), 1u);
  uint8_t b = 0;
  mem.read(0x40000000 + Memory::PAGE_SIZE + 7, &b, 1);
  EXPECT_EQ(b, 0x5a);
  mem.write(0x40000000, zeros.data(), zeros.size()); // clears the allocated page
  mem.read(0x40000000 + Memory::PAGE_SIZE + 7, &b, 1);
  EXPECT_EQ(b, 0);
  EXPECT_EQ(mem.pages_allocated(), 1u);
  // The debug transport (what the ELF loader uses) follows the same rule.
  ScriptInitiator cpu("cpu");
  cpu.out.bind(mem.in);
  std::vector<uint8_t> big(1 << 20, 0);
  cpu.script = [&](ScriptInitiator& c) {
    for (uint64_t a = 0x10000000; a < 0x10000000 + (64u << 20); a += big.size())
      EXPECT_EQ(c.debug(true, a, big.data(), static_cast<unsigned>(big.size())), big.size());
    sc_time d;
    uint32_t v = 0;
    EXPECT_EQ(c.access(true, 0x20000000, &v, 4, d), tlm::TLM_OK_RESPONSE); // a zero store
  };
  sc_core::sc_start();
  EXPECT_EQ(mem.pages_allocated(), 1u);
}

TEST(Memory, CountsBytesPerLabelledRegion) {
  Memory mem("mem", paper_memory());
  mem.label_region("firmware", 0x0, 0x1000);
  mem.label_region("nodes", 0x10000, 0x100);
  EXPECT_THROW(mem.label_region("triangles", 0x10080, 0x100), std::invalid_argument);
  try {
    mem.label_region("triangles", 0x10080, 0x100);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nodes"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("triangles"), std::string::npos) << e.what();
  }
  ScriptInitiator cpu("cpu");
  cpu.out.bind(mem.in);
  cpu.script = [&](ScriptInitiator& c) {
    sc_time d;
    uint8_t buf[256] = {};
    c.access(false, 0x100, buf, 16, d);   // firmware read 16
    c.access(true, 0x10000, buf, 64, d);  // nodes write 64
    c.access(false, 0x100F0, buf, 32, d); // 16 in nodes, 16 unlabelled
    c.access(false, 0x50000, buf, 8, d);  // unlabelled
  };
  sc_core::sc_start();
  auto value = [&](const char* path) {
    const auto* s = dynamic_cast<const vp::Counter*>(mem.stats().find(path));
    EXPECT_NE(s, nullptr) << path;
    return s ? s->value() : 0;
  };
  EXPECT_EQ(value("regions.firmware.bytes_read"), 16u);
  EXPECT_EQ(value("regions.firmware.bytes_written"), 0u);
  EXPECT_EQ(value("regions.nodes.bytes_written"), 64u);
  EXPECT_EQ(value("regions.nodes.bytes_read"), 16u);
  EXPECT_EQ(value("unlabelled_bytes_read"), 24u);
  EXPECT_EQ(value("reads"), 3u);
  EXPECT_EQ(value("writes"), 1u);
  const auto json = mem.stats().to_json();
  EXPECT_TRUE(json.contains("mem.regions.nodes.bytes_read"));
  EXPECT_TRUE(json.contains("mem.module0.utilisation"));
}

TEST(Memory, RegionByteCountsMatchAByteByByteCount) {
  // Regions within a page, across pages, page-aligned, sharing pages with a neighbour,
  // labelled between accesses; accesses of 1 to 300 bytes anywhere, across page edges.
  Memory::Params p = paper_memory();
  p.size = 64 * Memory::PAGE_SIZE;
  Memory mem("mem", p);
  struct Label {
    const char* name;
    uint64_t base;
    uint64_t size;
  };
  const uint64_t page = Memory::PAGE_SIZE;
  const Label labels[] = {{"small", 0x100, 0x40},
                          {"aligned", 4 * page, 3 * page},
                          {"unaligned", 9 * page - 0x80, 2 * page + 0x100},
                          {"neighbour", 11 * page + 0x80, 0x200},
                          {"tail", 60 * page + 0x10, 4 * page - 0x10}};
  std::vector<int> owner(p.size, -1); // label index of every byte
  std::vector<uint64_t> want_read(std::size(labels) + 1), want_written(std::size(labels) + 1);
  std::mt19937_64 rng(5);
  auto access = [&](unsigned n) {
    for (unsigned i = 0; i < n; ++i) {
      const uint64_t bytes = 1 + rng() % 300;
      const uint64_t addr = rng() % (p.size - bytes + 1);
      const bool is_read = rng() % 2;
      mem.account(addr, bytes, is_read);
      for (uint64_t a = addr; a < addr + bytes; ++a)
        ++(is_read ? want_read : want_written)[static_cast<size_t>(owner[a] + 1)];
    }
  };
  auto value = [&](const std::string& path) {
    const auto* s = dynamic_cast<const vp::Counter*>(mem.stats().find(path));
    EXPECT_NE(s, nullptr) << path;
    return s ? s->value() : 0;
  };
  auto check = [&](size_t labelled) {
    EXPECT_EQ(value("unlabelled_bytes_read"), want_read[0]);
    EXPECT_EQ(value("unlabelled_bytes_written"), want_written[0]);
    for (size_t k = 0; k < labelled; ++k) {
      const std::string g = fmt::format("regions.{}.", labels[k].name);
      EXPECT_EQ(value(g + "bytes_read"), want_read[k + 1]) << labels[k].name;
      EXPECT_EQ(value(g + "bytes_written"), want_written[k + 1]) << labels[k].name;
    }
  };
  access(2000);
  for (size_t k = 0; k < std::size(labels); ++k) {
    // Label in an order that inserts before existing regions too.
    const size_t j = (k * 3) % std::size(labels);
    mem.label_region(labels[j].name, labels[j].base, labels[j].size);
    for (uint64_t a = labels[j].base; a < labels[j].base + labels[j].size; ++a)
      owner[a] = static_cast<int>(j);
    access(2000);
  }
  check(std::size(labels));
}

TEST(Memory, FunctionalModeGrantsPageDmiAndTheSwitchInvalidates) {
  Memory::Params p = paper_memory();
  p.timed = false;
  Memory mem("mem", p);
  ScriptInitiator cpu("cpu");
  cpu.out.bind(mem.in);
  cpu.script = [&](ScriptInitiator& c) {
    uint32_t v = 0xCAFEF00D;
    sc_time d = sc_core::SC_ZERO_TIME;
    EXPECT_EQ(c.access(true, 0x12344, &v, 4, d), tlm::TLM_OK_RESPONSE);
    EXPECT_EQ(d, sc_core::SC_ZERO_TIME); // functional: no delay
    EXPECT_TRUE(c.last_dmi_hint);
    tlm::tlm_dmi dmi;
    ASSERT_TRUE(c.dmi(0x12345, dmi));
    EXPECT_EQ(dmi.get_start_address(), 0x10000u);
    EXPECT_EQ(dmi.get_end_address(), 0x1FFFFu);
    EXPECT_TRUE(dmi.is_read_write_allowed());
    uint32_t seen = 0;
    std::memcpy(&seen, dmi.get_dmi_ptr() + 0x2344, 4);
    EXPECT_EQ(seen, 0xCAFEF00Du);
    const uint32_t w = 0x0BADC0DE;
    std::memcpy(dmi.get_dmi_ptr() + 0x100, &w, 4);
    mem.set_timed(true);
    EXPECT_EQ(c.invalidations.size(), 1u);
    tlm::tlm_dmi denied;
    EXPECT_FALSE(c.dmi(0x12345, denied));
    d = sc_core::SC_ZERO_TIME;
    EXPECT_EQ(c.access(false, 0x10100, &seen, 4, d), tlm::TLM_OK_RESPONSE);
    EXPECT_EQ(seen, 0x0BADC0DEu);
    EXPECT_FALSE(c.last_dmi_hint);
    EXPECT_EQ(d, CYCLE * 20);
  };
  sc_core::sc_start();
  ASSERT_EQ(cpu.invalidations.size(), 1u);
  EXPECT_EQ(cpu.invalidations[0].first, 0u);
  EXPECT_EQ(cpu.invalidations[0].second, p.size - 1);
}

TEST(Memory, BadAccessesAnswerWithErrorsAndOneLogLineEach) {
  Memory::Params p = paper_memory();
  p.size = 1 << 20;
  Memory mem("mem", p);
  ScriptInitiator cpu("cpu");
  cpu.out.bind(mem.in);
  auto& log = vp::Log::get();
  log.set_console_level(vp::LogLevel::ERROR);
  log.reset_counts();
  cpu.script = [&](ScriptInitiator& c) {
    sc_time d;
    uint8_t buf[8] = {};
    EXPECT_EQ(c.access(false, 1 << 20, buf, 4, d), tlm::TLM_ADDRESS_ERROR_RESPONSE);
    EXPECT_EQ(c.access(true, (1 << 20) - 2, buf, 4, d), tlm::TLM_ADDRESS_ERROR_RESPONSE);
    EXPECT_EQ(c.debug(false, (1 << 20) - 2, buf, 8), 2u);
  };
  sc_core::sc_start();
  EXPECT_EQ(log.count(vp::LogLevel::WARNING), 2u);
}

TEST(Memory, RejectsBadParametersNamingThem) {
  Memory::Params bad = paper_memory();
  bad.interleave_bytes = 48;
  try {
    Memory mem("bad", bad);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("interleave_bytes 48"), std::string::npos) << e.what();
  }
  vp::Config cfg;
  cfg.set_from_string("memory.interleave_bytes=48");
  try {
    Memory::params_from(cfg, "memory", CYCLE);
    ADD_FAILURE() << "no exception";
  } catch (const vp::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("memory: interleave_bytes 48"), std::string::npos)
        << e.what();
  }
  vp::Config given;
  given.set_from_string("memory.modules=4");
  given.set_from_string("memory.latency_cycles=250");
  const Memory::Params p = Memory::params_from(given, "memory", CYCLE);
  EXPECT_EQ(p.modules, 4u);
  EXPECT_EQ(p.latency_cycles, 250u);
  EXPECT_EQ(p.bytes_per_cycle, 8u);
  EXPECT_NO_THROW(given.check_unused());
}

TEST(Memory, HonoursByteEnablesAndRejectsStreaming) {
  Memory mem("mem", paper_memory());
  const uint64_t before = 0x1111111111111111;
  mem.write(0x40, &before, 8);
  ScriptInitiator cpu("cpu");
  cpu.out.bind(mem.in);
  auto& log = vp::Log::get();
  log.set_console_level(vp::LogLevel::ERROR);
  log.reset_counts();
  cpu.script = [&](ScriptInitiator& c) {
    uint8_t data[8] = {0xA0, 0xA1, 0xA2, 0xA3, 0xA4, 0xA5, 0xA6, 0xA7};
    uint8_t enables[2] = {TLM_BYTE_ENABLED, TLM_BYTE_DISABLED}; // repeats over the data
    tlm::tlm_generic_payload tx;
    tx.set_command(tlm::TLM_WRITE_COMMAND);
    tx.set_address(0x40);
    tx.set_data_ptr(data);
    tx.set_data_length(8);
    tx.set_streaming_width(8);
    tx.set_byte_enable_ptr(enables);
    tx.set_byte_enable_length(2);
    sc_time d;
    c.out->b_transport(tx, d);
    EXPECT_EQ(tx.get_response_status(), tlm::TLM_OK_RESPONSE);
    tx.set_byte_enable_ptr(nullptr);
    tx.set_byte_enable_length(0);
    tx.set_streaming_width(4);
    c.out->b_transport(tx, d);
    EXPECT_EQ(tx.get_response_status(), tlm::TLM_BURST_ERROR_RESPONSE);
  };
  sc_core::sc_start();
  uint8_t after[8];
  mem.read(0x40, after, 8);
  const uint8_t expected[8] = {0xA0, 0x11, 0xA2, 0x11, 0xA4, 0x11, 0xA6, 0x11};
  EXPECT_EQ(std::memcmp(after, expected, 8), 0);
  EXPECT_EQ(log.count(vp::LogLevel::WARNING), 1u);
}

TEST(Memory, ByteEnableRunsMatchAByteByByteModel) {
  // Random enable patterns (long runs, single bytes, values other than 0x00 / 0xff, which
  // count as disabled), shorter than the data (repeating) or not, reads and writes.
  Memory mem("mem", paper_memory());
  std::vector<uint8_t> model(4096);
  std::mt19937_64 rng(9);
  for (auto& b : model)
    b = static_cast<uint8_t>(rng());
  mem.write(0, model.data(), model.size());
  ScriptInitiator cpu("cpu");
  cpu.out.bind(mem.in);
  cpu.script = [&](ScriptInitiator& c) {
    for (int n = 0; n < 400; ++n) {
      const unsigned len = 1 + static_cast<unsigned>(rng() % 200);
      const unsigned be_len = rng() % 4 == 0 ? 1 + static_cast<unsigned>(rng() % len) : len;
      std::vector<uint8_t> enables(be_len);
      for (unsigned i = 0; i < be_len;) {
        const unsigned run = std::min<unsigned>(be_len - i, 1 + static_cast<unsigned>(rng() % 24));
        const uint8_t kind = rng() % 8 == 0 ? static_cast<uint8_t>(1 + rng() % 254)
                             : rng() % 2    ? TLM_BYTE_ENABLED
                                            : TLM_BYTE_DISABLED;
        std::fill_n(enables.begin() + i, run, kind);
        i += run;
      }
      const uint64_t addr = rng() % (model.size() - len + 1);
      const bool write = rng() % 2;
      std::vector<uint8_t> data(len);
      for (auto& b : data)
        b = static_cast<uint8_t>(rng());
      const std::vector<uint8_t> sent = data;
      tlm::tlm_generic_payload tx;
      tx.set_command(write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND);
      tx.set_address(addr);
      tx.set_data_ptr(data.data());
      tx.set_data_length(len);
      tx.set_streaming_width(len);
      tx.set_byte_enable_ptr(enables.data());
      tx.set_byte_enable_length(be_len);
      sc_time d;
      c.out->b_transport(tx, d);
      ASSERT_EQ(tx.get_response_status(), tlm::TLM_OK_RESPONSE);
      for (unsigned i = 0; i < len; ++i) {
        const bool on = enables[i % be_len] == TLM_BYTE_ENABLED;
        if (write && on)
          model[addr + i] = sent[i];
        if (!write) {
          ASSERT_EQ(data[i], on ? model[addr + i] : sent[i]) << "request " << n << " byte " << i;
        }
      }
    }
  };
  sc_core::sc_start();
  std::vector<uint8_t> after(model.size());
  mem.read(0, after.data(), after.size());
  EXPECT_EQ(after, model);
}

namespace {
Memory::Params dram_memory(Memory::PagePolicy policy) {
  Memory::Params p = paper_memory(20);
  p.timing = Memory::Timing::DRAM;
  p.dram.banks = 4;
  p.dram.row_bytes = 1024;
  p.dram.trcd_cycles = 11;
  p.dram.trp_cycles = 13;
  p.dram.page_policy = policy;
  return p;
}
/// The module-local address of a DRAM row of module 0: rows of 1 KiB, four banks, module 0's
/// bytes are every eighth 64-byte chunk.
uint64_t module0(uint64_t local) {
  return (local / 64) * 8 * 64 + local % 64;
}
uint64_t delay_cycles(const sc_time& d) {
  return static_cast<uint64_t>(std::llround(d / CYCLE));
}
} // namespace

// Open-page DRAM: a hit takes L, a miss L + tRCD, a conflict L + tRP + tRCD, each unloaded;
// the rows and banks follow the module-local address.
TEST(Memory, DramRowHitMissAndConflictLatencies) {
  vp::StatGroup stats("sys");
  Memory mem("mem", dram_memory(Memory::PagePolicy::OPEN), &stats);
  ScriptInitiator cpu("cpu");
  cpu.out.bind(mem.in);
  std::vector<uint64_t> got;
  cpu.script = [&](ScriptInitiator& c) {
    uint32_t word = 0;
    const uint64_t row = 1024, bank_stride = 4 * row; // the next row of the same bank
    for (uint64_t local :
         {uint64_t{0}, uint64_t{8}, bank_stride, bank_stride + 64, row, uint64_t{0}}) {
      sc_time d = sc_core::SC_ZERO_TIME;
      EXPECT_EQ(c.access(false, module0(local), &word, 4, d), tlm::TLM_OK_RESPONSE);
      got.push_back(delay_cycles(d));
      sc_core::wait(1000, SC_NS); // unloaded: every bank idle again
    }
  };
  sc_core::sc_start();
  // miss (bank 0 row 0), hit, conflict (bank 0 row 1), hit, miss (bank 1), conflict (row 0)
  EXPECT_EQ(got, (std::vector<uint64_t>{31, 20, 44, 20, 31, 44}));
  const nlohmann::json j = stats.to_json();
  EXPECT_EQ(j["sys.mem.module0.row_hits"]["value"], 2);
  EXPECT_EQ(j["sys.mem.module0.row_misses"]["value"], 2);
  EXPECT_EQ(j["sys.mem.module0.row_conflicts"]["value"], 2);
  EXPECT_NEAR(j["sys.mem.module0.row_hit_rate"]["value"].get<double>(), 2.0 / 6, 1e-12);
}

// Closed-page DRAM: every access opens its row (L + tRCD) and the precharge after it keeps
// the bank busy for tRP, which a back-to-back access to the same bank waits for.
TEST(Memory, DramClosedPagePrechargesAfterEveryAccess) {
  vp::StatGroup stats("sys");
  Memory mem("mem", dram_memory(Memory::PagePolicy::CLOSED), &stats);
  ScriptInitiator cpu("cpu");
  cpu.out.bind(mem.in);
  std::vector<uint64_t> got;
  cpu.script = [&](ScriptInitiator& c) {
    uint32_t word = 0;
    sc_time d = sc_core::SC_ZERO_TIME;
    c.access(false, module0(0), &word, 4, d);
    got.push_back(delay_cycles(d));
    sc_core::wait(1000, SC_NS);
    d = sc_core::SC_ZERO_TIME;
    c.access(false, module0(8), &word, 4, d); // the same row: a miss again
    got.push_back(delay_cycles(d));
    d = sc_core::SC_ZERO_TIME; // at once, same bank: after activate 11 + beat 1 + precharge 13
    c.access(false, module0(16), &word, 4, d);
    got.push_back(delay_cycles(d));
  };
  sc_core::sc_start();
  EXPECT_EQ(got, (std::vector<uint64_t>{31, 31, 25 + 31}));
  const nlohmann::json j = stats.to_json();
  EXPECT_EQ(j["sys.mem.module0.row_misses"]["value"], 3);
  EXPECT_EQ(j["sys.mem.module0.row_hits"]["value"], 0);
}

TEST(Memory, DramKeysAreCheckedAndNamed) {
  vp::Config cfg;
  cfg.set_from_string("mem.timing=dram");
  cfg.set_from_string("mem.dram.row_bytes=1000");
  EXPECT_THROW(
      {
        try {
          Memory::params_from(cfg, "mem", CYCLE);
        } catch (const vp::ConfigError& e) {
          EXPECT_NE(std::string(e.what()).find("mem: dram.row_bytes 1000"), std::string::npos);
          throw;
        }
      },
      vp::ConfigError);
  vp::Config bad;
  bad.set_from_string("mem.timing=sdram");
  EXPECT_THROW(Memory::params_from(bad, "mem", CYCLE), vp::ConfigError);
}

// Every initiator behind the router is its own group under memory.initiators: requests,
// bytes and queueing per initiator, and bandwidth as a derived statistic.
TEST(Memory, CountsEveryInitiatorSeparately) {
  System sys("att", 2, 1, paper_memory(20), true);
  for (uint64_t i = 0; i < 16; ++i) { // both hammer module 0: one queues behind the other
    sys.inits[0]->requests.push_back({i * 8, i * 512, 64, false});
    sys.inits[1]->requests.push_back({i * 8, i * 512 + 0x100000, 64, true});
  }
  sys.inits[1]->requests.push_back({200, 0x200000, 8, false});
  sc_core::sc_start();
  const nlohmann::json j = sys.stats.to_json();
  EXPECT_EQ(j["sys.att_mem.initiators.init0.requests"]["value"], 16);
  EXPECT_EQ(j["sys.att_mem.initiators.init0.bytes_read"]["value"], 16 * 64);
  EXPECT_EQ(j["sys.att_mem.initiators.init0.bytes_written"]["value"], 0);
  EXPECT_EQ(j["sys.att_mem.initiators.init1.requests"]["value"], 17);
  EXPECT_EQ(j["sys.att_mem.initiators.init1.bytes_written"]["value"], 16 * 64);
  EXPECT_EQ(j["sys.att_mem.initiators.init1.bytes_read"]["value"], 8);
  // 64 bytes are 8 beats on one module: the two streams share it, so someone queues.
  const double q0 = j["sys.att_mem.initiators.init0.queue_cycles"]["sum"];
  const double q1 = j["sys.att_mem.initiators.init1.queue_cycles"]["sum"];
  EXPECT_GT(q0 + q1, 0.0);
  EXPECT_EQ(std::min(j["sys.att_mem.initiators.init0.queue_cycles"]["min"].get<double>(),
                     j["sys.att_mem.initiators.init1.queue_cycles"]["min"].get<double>()),
            0); // the first request is unloaded
  EXPECT_EQ(j["sys.att_mem.initiators.init1.queue_cycles"]["count"], 17);
  // The router has each initiator's latency: the bus (1 cycle), L and 7 more beats unloaded.
  EXPECT_EQ(std::min(j["sys.att_bus.init0.latency_cycles"]["min"].get<double>(),
                     j["sys.att_bus.init1.latency_cycles"]["min"].get<double>()),
            1 + 20 + 7);
  const double bw = j["sys.att_mem.bandwidth"]["value"];
  const double bw0 = j["sys.att_mem.initiators.init0.bandwidth"]["value"];
  const double bw1 = j["sys.att_mem.initiators.init1.bandwidth"]["value"];
  EXPECT_GT(bw0, 0.0);
  EXPECT_NEAR(bw, bw0 + bw1, 1e-9);
  EXPECT_NEAR(j["sys.att_mem.module0.bandwidth"]["value"].get<double>(), bw, 1e-9);
}

// A shared region reads the loader's bytes in place: whole pages are not copied until the
// first write (or DMI grant), which copies just that page and leaves the loader's bytes alone;
// partial pages at the region's ends are copied at once.
TEST(Memory, SharedRegionsAreReadInPlaceAndCopiedOnWrite) {
  vp::StatGroup stats("sys");
  Memory::Params mp = paper_memory();
  mp.timed = false; // functional: DMI granted
  Memory mem("mem", mp, &stats);
  constexpr uint64_t PAGE = Memory::PAGE_SIZE;
  auto bytes = std::make_shared<std::vector<uint8_t>>(4 * PAGE + 100);
  for (size_t i = 0; i < bytes->size(); ++i)
    (*bytes)[i] = static_cast<uint8_t>(i * 7 + 1);
  const std::vector<uint8_t> original = *bytes;
  const uint64_t base = 3 * PAGE + 50; // pages 4, 5 and 6 are whole, 3 and 7 partial
  mem.share(base, bytes->size(), bytes->data(), bytes);
  const auto pages = [&](const char* k) { return stats.to_json()[k]["value"].get<double>(); };
  EXPECT_EQ(pages("sys.mem.shared_pages"), 3);
  EXPECT_EQ(pages("sys.mem.pages"), 2);
  std::vector<uint8_t> back(bytes->size());
  mem.read(base, back.data(), back.size());
  EXPECT_EQ(back, original);

  ScriptInitiator cpu("cpu");
  cpu.out.bind(mem.in);
  cpu.script = [&](ScriptInitiator& c) {
    uint32_t word = 0xdeadbeef;
    sc_time d = sc_core::SC_ZERO_TIME;
    EXPECT_EQ(c.access(true, 5 * PAGE + 8, &word, 4, d), tlm::TLM_OK_RESPONSE); // copies page 5
    tlm::tlm_dmi dmi;
    EXPECT_TRUE(c.dmi(6 * PAGE, dmi)); // a DMI grant copies page 6 too
    dmi.get_dmi_ptr()[0] ^= 0xff;
  };
  sc_core::sc_start();
  EXPECT_EQ(*bytes, original); // the loader's bytes never change
  EXPECT_EQ(pages("sys.mem.shared_pages"), 1);
  EXPECT_EQ(pages("sys.mem.pages"), 4);
  mem.read(base, back.data(), back.size());
  std::vector<uint8_t> want = original;
  const uint32_t word = 0xdeadbeef;
  std::memcpy(&want[5 * PAGE + 8 - base], &word, 4);
  want[6 * PAGE - base] ^= 0xff;
  EXPECT_EQ(back, want);
}
