// The GrUG unit as a TLM device, with a stimulus module on real sockets: registers (reset
// values, access rules, configuration lock, interrupts), request results, latency (2 + 5 +
// hit latency), throughput (`lanes` rays per cycle), miss stalls over the bus, non-blocking
// misses, and hit/miss sequences against the reference cache model.

#include "models/grug/generated/grug_regs.h"
#include "models/grug/grug_unit.h"
#include "models/grug_core/grug_projection.h"
#include "tests/grug_core/reference_cache.h"

#include "firmware/include/grug_layout.h"
#include "tlm/log.h"
#include "tlm/memory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <vector>

namespace {

namespace rdl = grug::grug_regs;
using sc_core::SC_NS;
using sc_core::sc_time;

const sc_time CYCLE(1, SC_NS);
constexpr uint32_t MEMORY_LATENCY = 20;
constexpr uint64_t HASH_BASE = 0x0010'0000;
constexpr uint64_t GROUP_BASE = 0x0200'0000;

/// Register accesses and warp-wide requests from one SC_THREAD running the test's script.
class Stimulus : public sc_core::sc_module {
public:
  tlm_utils::simple_initiator_socket<Stimulus> regs{"regs"};
  sc_core::sc_port<grug::TravIf> trav_port{"trav_port"};
  std::function<void(Stimulus&)> script;

  SC_HAS_PROCESS(Stimulus);
  explicit Stimulus(const sc_core::sc_module_name& name) : sc_core::sc_module(name) {
    SC_THREAD(run);
  }

  tlm::tlm_response_status access(tlm::tlm_command cmd, uint32_t offset, uint32_t& value,
                                  unsigned length = 4) {
    unsigned char buf[8] = {};
    std::memcpy(buf, &value, 4);
    tlm::tlm_generic_payload gp;
    gp.set_command(cmd);
    gp.set_address(offset);
    gp.set_data_ptr(buf);
    gp.set_data_length(length);
    gp.set_streaming_width(length);
    gp.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    sc_time delay = sc_core::SC_ZERO_TIME;
    regs->b_transport(gp, delay);
    wait(delay);
    std::memcpy(&value, buf, 4);
    return gp.get_response_status();
  }
  uint32_t read(uint32_t offset) {
    uint32_t v = 0xDEADBEEF;
    EXPECT_EQ(access(tlm::TLM_READ_COMMAND, offset, v), tlm::TLM_OK_RESPONSE) << offset;
    return v;
  }
  void write(uint32_t offset, uint32_t value) {
    EXPECT_EQ(access(tlm::TLM_WRITE_COMMAND, offset, value), tlm::TLM_OK_RESPONSE) << offset;
  }
  tlm::tlm_response_status try_write(uint32_t offset, uint32_t value) {
    return access(tlm::TLM_WRITE_COMMAND, offset, value);
  }

  /// Issues `request` now; waits until it is answered; returns its latency in cycles.
  uint64_t trav(const grug::TravRequest& request, grug::TravResponse& response,
                bool wait_for_result = true) {
    sc_time delay = sc_core::SC_ZERO_TIME;
    trav_port->trav(request, response, delay);
    if (wait_for_result)
      wait(delay);
    return static_cast<uint64_t>(delay / CYCLE);
  }

  /// The standard scene setup: grid 2^log2, entry bytes, tables, enable.
  void configure(unsigned log2 = 7, uint32_t entry_bytes = 2) {
    write(rdl::CONFIG_OFFSET, log2 | entry_bytes << rdl::CONFIG_ENTRY_BYTES_LSB);
    write(rdl::HASH_TABLE_BASE_OFFSET, static_cast<uint32_t>(HASH_BASE));
    write(rdl::GROUP_TABLE_BASE_OFFSET, static_cast<uint32_t>(GROUP_BASE));
    write(rdl::CTRL_OFFSET, rdl::CTRL_ENABLE_MASK);
  }

private:
  void run() {
    if (script)
      script(*this);
  }
};

/// A bare initiator socket, driven from the stimulus thread.
struct Probe : sc_core::sc_module {
  tlm_utils::simple_initiator_socket<Probe> out{"out"};
  explicit Probe(const sc_core::sc_module_name& name) : sc_core::sc_module(name) {}
};

/// Group index stored for a cell (a fixed scramble, so neighbouring cells differ).
uint32_t group_of_cell(uint32_t cell, uint32_t entry_bytes) {
  const uint32_t v = cell * 2654435761u >> 7;
  return entry_bytes == 2 ? (v & 0xFFFFu) : v & 0x00FFFFFFu;
}

vp::Memory::Params memory_params() {
  vp::Memory::Params p;
  p.size = uint64_t{1} << 28;
  p.latency_cycles = MEMORY_LATENCY;
  p.cycle = CYCLE;
  return p;
}

/// Unit + memory + stimulus, a hash table for grids 7 with `entry_bytes` entries.
struct Bench {
  vp::StatGroup stats{"bench"};
  vp::Memory memory;
  grug::GrugUnit unit;
  Stimulus stim{"stim"};
  sc_core::sc_signal<bool> irq{"irq"};

  explicit Bench(const grug::GrugUnitParams& params = grug::GrugUnitParams{},
                 uint32_t entry_bytes = 2)
      : memory("memory", memory_params(), &stats), unit("grug", params, &stats) {
    stim.regs.bind(unit.in);
    stim.trav_port.bind(unit.trav_in);
    unit.out.bind(memory.in);
    unit.irq.bind(irq);
    fill_hash_table(7, entry_bytes);
  }

  void fill_hash_table(unsigned log2, uint32_t entry_bytes) {
    const uint32_t cells = 1u << (3 * log2);
    std::vector<uint8_t> table(uint64_t{cells} * entry_bytes);
    for (uint32_t c = 0; c < cells; ++c) {
      const uint32_t g = group_of_cell(c, entry_bytes);
      std::memcpy(&table[uint64_t{c} * entry_bytes], &g, entry_bytes); // little-endian host
    }
    memory.write(HASH_BASE, table.data(), table.size());
  }

  void run(std::function<void(Stimulus&)> script) {
    stim.script = std::move(script);
    sc_core::sc_start();
  }
};

/// A request whose active lanes start at `points` with direction d and tmin.
grug::TravRequest make_request(const std::vector<std::array<float, 3>>& points,
                               uint32_t lane_count = 16, std::array<float, 3> d = {0, 0, 0},
                               float tmin = 0.0f) {
  grug::TravRequest r;
  r.lane_count = lane_count;
  for (size_t i = 0; i < points.size(); ++i) {
    r.active_mask |= 1u << i;
    for (int a = 0; a < 3; ++a) {
      r.ray[i].origin[a] = points[i][a];
      r.ray[i].direction[a] = d[a];
    }
    r.tmin[i] = tmin;
  }
  return r;
}

uint32_t expected_group(float x, float y, float z, unsigned log2, uint32_t entry_bytes) {
  const uint32_t cell = grug::hash_point(x, y, z, grug::GridSize(log2)).cell;
  return static_cast<uint32_t>(GROUP_BASE +
                               uint64_t{group_of_cell(cell, entry_bytes)} * sizeof(GrugGroup));
}

TEST(GrugUnit, ResetValuesAndAccessRulesOfEveryRegister) {
  Bench bench;
  bench.run([](Stimulus& s) {
    // Every register reads its reset value (the cache geometry is the configured one, equal
    // to the RDL defaults here).
    for (const vp::RegisterSpec& spec : rdl::REGISTERS)
      EXPECT_EQ(s.read(spec.offset), spec.reset) << spec.name;
    // Read-only registers answer writes with a command error and keep their value.
    for (uint32_t off : {rdl::ID_OFFSET, rdl::VERSION_OFFSET, rdl::STATUS_OFFSET,
                         rdl::CACHE_SIZE_OFFSET, rdl::CACHE_WAYS_OFFSET, rdl::CACHE_LINE_OFFSET}) {
      EXPECT_EQ(s.try_write(off, 0x12345678u), tlm::TLM_COMMAND_ERROR_RESPONSE) << off;
    }
    EXPECT_EQ(s.read(rdl::ID_OFFSET), 0x47525547u);
    // Read-write configuration takes the field bits only.
    s.write(rdl::CONFIG_OFFSET, 0xFFFFFFFFu);
    EXPECT_EQ(s.read(rdl::CONFIG_OFFSET), rdl::CONFIG_GRID_LOG2_MASK |
                                              rdl::CONFIG_ENTRY_BYTES_MASK |
                                              rdl::CONFIG_CELL_ORDER_MASK);
    s.write(rdl::HASH_TABLE_BASE_OFFSET, 0x90001000u);
    EXPECT_EQ(s.read(rdl::HASH_TABLE_BASE_OFFSET), 0x90001000u);
    s.write(rdl::INT_ENABLE_OFFSET, 0xFFu);
    EXPECT_EQ(s.read(rdl::INT_ENABLE_OFFSET), 0xFu);
    s.write(rdl::INT_ENABLE_OFFSET, 0);
    // Single-pulse controls read as 0.
    s.write(rdl::CACHE_CTRL_OFFSET, 1);
    EXPECT_EQ(s.read(rdl::CACHE_CTRL_OFFSET), 0u);
    s.write(rdl::PERF_CTRL_OFFSET, 1);
    EXPECT_EQ(s.read(rdl::PERF_CTRL_OFFSET), 0u);
    // Unmapped offsets and non-word accesses are answered with errors, not crashes.
    uint32_t v = 0;
    EXPECT_EQ(s.access(tlm::TLM_READ_COMMAND, 0x024, v), tlm::TLM_ADDRESS_ERROR_RESPONSE);
    EXPECT_EQ(s.access(tlm::TLM_READ_COMMAND, 0x800, v), tlm::TLM_ADDRESS_ERROR_RESPONSE);
    EXPECT_EQ(s.access(tlm::TLM_READ_COMMAND, rdl::ID_OFFSET, v, 2), tlm::TLM_BURST_ERROR_RESPONSE);
  });
}

TEST(GrugUnit, ErrorFlagsAreWriteOneToClearAndPerfCountersClearOnWrite) {
  Bench bench;
  bench.run([](Stimulus& s) {
    s.configure();
    grug::TravResponse rsp;
    s.trav(make_request({{2.0f, 0.0f, 0.0f}, {NAN, 0.0f, 0.0f}}), rsp);
    EXPECT_EQ(s.read(rdl::ERROR_OFFSET), rdl::ERROR_RANGE_MASK | rdl::ERROR_NAN_INF_MASK);
    EXPECT_EQ(s.read(rdl::PERF_ERRORS_OFFSET), 2u);
    EXPECT_EQ(s.read(rdl::PERF_REQUESTS_OFFSET), 1u);
    EXPECT_EQ(s.read(rdl::PERF_RAYS_OFFSET), 2u);
    s.write(rdl::ERROR_OFFSET, rdl::ERROR_RANGE_MASK);
    EXPECT_EQ(s.read(rdl::ERROR_OFFSET), rdl::ERROR_NAN_INF_MASK);
    s.write(rdl::PERF_RAYS_OFFSET, 0x1234);
    EXPECT_EQ(s.read(rdl::PERF_RAYS_OFFSET), 0u);
    EXPECT_EQ(s.read(rdl::PERF_REQUESTS_OFFSET), 1u);
    s.write(rdl::PERF_CTRL_OFFSET, rdl::PERF_CTRL_CLEAR_MASK);
    EXPECT_EQ(s.read(rdl::PERF_REQUESTS_OFFSET), 0u);
    EXPECT_EQ(s.read(rdl::PERF_ERRORS_OFFSET), 0u);
  });
}

TEST(GrugUnit, EnableWithInvalidConfigIsRefusedAndInterrupts) {
  Bench bench;
  bool irq_seen = false;
  bench.run([&](Stimulus& s) {
    s.write(rdl::INT_ENABLE_OFFSET, rdl::INT_ENABLE_CONFIG_INVALID_MASK);
    s.write(rdl::CONFIG_OFFSET, 6u | 2u << rdl::CONFIG_ENTRY_BYTES_LSB); // grid log2 6
    s.write(rdl::CTRL_OFFSET, rdl::CTRL_ENABLE_MASK);
    EXPECT_EQ(s.read(rdl::CTRL_OFFSET) & rdl::CTRL_ENABLE_MASK, 0u);
    EXPECT_EQ(s.read(rdl::ERROR_OFFSET), rdl::ERROR_CONFIG_INVALID_MASK);
    EXPECT_NE(s.read(rdl::STATUS_OFFSET) & rdl::STATUS_IRQ_MASK, 0u);
    sc_core::wait(sc_core::SC_ZERO_TIME);
    irq_seen = bench.irq.read();
    // Clearing the flag drops the line.
    s.write(rdl::ERROR_OFFSET, rdl::ERROR_CONFIG_INVALID_MASK);
    sc_core::wait(sc_core::SC_ZERO_TIME);
    EXPECT_FALSE(bench.irq.read());
    // Other invalid configurations: entry size 3, a misaligned table base.
    s.write(rdl::CONFIG_OFFSET, 7u | 3u << rdl::CONFIG_ENTRY_BYTES_LSB);
    s.write(rdl::CTRL_OFFSET, rdl::CTRL_ENABLE_MASK);
    EXPECT_EQ(s.read(rdl::CTRL_OFFSET) & rdl::CTRL_ENABLE_MASK, 0u);
    s.write(rdl::CONFIG_OFFSET, 7u | 4u << rdl::CONFIG_ENTRY_BYTES_LSB);
    s.write(rdl::HASH_TABLE_BASE_OFFSET, 0x1002);
    s.write(rdl::CTRL_OFFSET, rdl::CTRL_ENABLE_MASK);
    EXPECT_EQ(s.read(rdl::CTRL_OFFSET) & rdl::CTRL_ENABLE_MASK, 0u);
    EXPECT_EQ(s.read(rdl::PERF_ERRORS_OFFSET), 3u);
    // A valid one is accepted.
    s.configure();
    EXPECT_EQ(s.read(rdl::STATUS_OFFSET) & rdl::STATUS_ENABLED_MASK, rdl::STATUS_ENABLED_MASK);
  });
  EXPECT_TRUE(irq_seen);
}

TEST(GrugUnit, ConfigurationIsLockedWhileEnabled) {
  Bench bench;
  bench.run([](Stimulus& s) {
    s.configure();
    s.write(rdl::HASH_TABLE_BASE_OFFSET, 0x4000);
    s.write(rdl::CONFIG_OFFSET, 9u | 4u << rdl::CONFIG_ENTRY_BYTES_LSB);
    EXPECT_EQ(s.read(rdl::HASH_TABLE_BASE_OFFSET), HASH_BASE);
    EXPECT_EQ(s.read(rdl::CONFIG_OFFSET), 7u | 2u << rdl::CONFIG_ENTRY_BYTES_LSB);
    EXPECT_EQ(s.read(rdl::ERROR_OFFSET), rdl::ERROR_CONFIG_INVALID_MASK);
    EXPECT_EQ(s.read(rdl::PERF_ERRORS_OFFSET), 2u);
    // Disabled again, it accepts the write.
    s.write(rdl::CTRL_OFFSET, 0);
    s.write(rdl::HASH_TABLE_BASE_OFFSET, 0x4000);
    EXPECT_EQ(s.read(rdl::HASH_TABLE_BASE_OFFSET), 0x4000u);
  });
}

TEST(GrugUnit, SoftResetClearsStateButKeepsConfiguration) {
  Bench bench;
  bench.run([&](Stimulus& s) {
    s.configure();
    grug::TravResponse rsp;
    s.trav(make_request({{0.1f, 0.2f, 0.3f}, {2.0f, 0.0f, 0.0f}}), rsp);
    EXPECT_NE(s.read(rdl::ERROR_OFFSET), 0u);
    s.write(rdl::CTRL_OFFSET, rdl::CTRL_ENABLE_MASK | rdl::CTRL_SOFT_RESET_MASK);
    EXPECT_EQ(s.read(rdl::CTRL_OFFSET), 0u);
    EXPECT_EQ(s.read(rdl::ERROR_OFFSET), 0u);
    EXPECT_EQ(s.read(rdl::PERF_REQUESTS_OFFSET), 0u);
    EXPECT_EQ(s.read(rdl::HASH_TABLE_BASE_OFFSET), HASH_BASE);
    EXPECT_FALSE(bench.unit.cache().contains(HASH_BASE));
  });
}

TEST(GrugUnit, ReturnsTheGroupOfTheProjectedPoint) {
  Bench bench(grug::GrugUnitParams{}, 4);
  bench.run([](Stimulus& s) {
    s.configure(7, 4);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    for (int round = 0; round < 50; ++round) {
      grug::TravRequest r;
      r.lane_count = 16;
      r.active_mask = static_cast<uint32_t>(rng()) & 0xFFFFu;
      for (int lane = 0; lane < 16; ++lane) {
        for (int a = 0; a < 3; ++a) {
          r.ray[lane].origin[a] = unit(rng) * 0.5f;
          r.ray[lane].direction[a] = unit(rng);
        }
        r.tmin[lane] = unit(rng) * 0.5f + 0.5f;
      }
      grug::TravResponse rsp;
      s.trav(r, rsp);
      for (int lane = 0; lane < 16; ++lane) {
        if ((r.active_mask >> lane & 1u) == 0) {
          EXPECT_EQ(rsp.group[lane], 0u);
          continue;
        }
        const std::array<float, 3> o{r.ray[lane].origin[0], r.ray[lane].origin[1],
                                     r.ray[lane].origin[2]};
        const std::array<float, 3> d{r.ray[lane].direction[0], r.ray[lane].direction[1],
                                     r.ray[lane].direction[2]};
        const std::array<float, 3> p = grug::project(o, d, r.tmin[lane]);
        EXPECT_EQ(rsp.group[lane], expected_group(p[0], p[1], p[2], 7, 4)) << "lane " << lane;
      }
    }
    // A hand-checked point: the origin of grid 128 is cell (64, 64, 64).
    grug::TravResponse rsp;
    s.trav(make_request({{0.0f, 0.0f, 0.0f}}), rsp);
    const uint32_t cell = 64u << 14 | 64u << 7 | 64u;
    EXPECT_EQ(rsp.cell[0], cell);
    EXPECT_EQ(rsp.group[0], GROUP_BASE + group_of_cell(cell, 4) * 32u);
  });
}

TEST(GrugUnit, TwoByteEntriesAndOutOfRangeLanes) {
  Bench bench(grug::GrugUnitParams{}, 2);
  bench.run([](Stimulus& s) {
    s.configure(7, 2);
    grug::TravResponse rsp;
    s.trav(make_request({{0.25f, -0.5f, 0.75f}, {1.5f, -3.0f, 0.0f}, {INFINITY, 0, 0}}), rsp);
    EXPECT_EQ(rsp.group[0], expected_group(0.25f, -0.5f, 0.75f, 7, 2));
    // Outside [-1, 1]: clamped to the edge cell, still answered, ERROR.RANGE.
    EXPECT_EQ(rsp.group[1], expected_group(1.0f, -1.0f, 0.0f, 7, 2));
    EXPECT_EQ(rsp.errors[1], grug::HASH_ERR_RANGE);
    // Infinite: no group, ERROR.NAN_INF.
    EXPECT_EQ(rsp.group[2], GRUG_INSN_NO_GROUP);
    EXPECT_EQ(s.read(rdl::ERROR_OFFSET), rdl::ERROR_RANGE_MASK | rdl::ERROR_NAN_INF_MASK);
  });
}

TEST(GrugUnit, LatencyOfOneRequestIsPipelinePlusHitLatency) {
  Bench bench; // hit latency 1, 8 lanes
  bench.run([&](Stimulus& s) {
    s.configure();
    grug::TravResponse rsp;
    const auto req = make_request({{0.1f, 0.1f, 0.1f}});
    const uint64_t cold = s.trav(req, rsp); // miss: warms the line
    EXPECT_GT(cold, 2u + 5u + 1u);
    EXPECT_EQ(s.trav(req, rsp), 2u + 5u + 1u);
    // A full warp of 16 lanes in the same line, 8 lanes per cycle: one more cycle.
    const auto warp = make_request(std::vector<std::array<float, 3>>(16, {0.1f, 0.1f, 0.1f}));
    EXPECT_EQ(s.trav(warp, rsp), 2u + 5u + 1u + 1u);
  });
}

TEST(GrugUnit, HitLatencyIsAParameter) {
  grug::GrugUnitParams params;
  params.hit_latency = 3;
  Bench bench(params);
  bench.run([&](Stimulus& s) {
    s.configure();
    grug::TravResponse rsp;
    const auto req = make_request({{-0.3f, 0.6f, 0.9f}});
    s.trav(req, rsp);
    EXPECT_EQ(s.trav(req, rsp), 2u + 5u + 3u);
  });
}

TEST(GrugUnit, StreamSustainsLanesRaysPerCycle) {
  {
    constexpr uint32_t lanes = 4; // a 16-lane warp takes 4 cycles
    grug::GrugUnitParams params;
    params.lanes = lanes;
    Bench bench(params);
    bench.run([&](Stimulus& s) {
      s.configure();
      const auto warp = make_request(std::vector<std::array<float, 3>>(16, {0.1f, 0.1f, 0.1f}));
      grug::TravResponse rsp;
      s.trav(warp, rsp); // warm the line
      // 100 warps issued in the same cycle without waiting: they queue in the pipeline.
      constexpr uint64_t WARPS = 100;
      uint64_t last = 0;
      for (uint64_t i = 0; i < WARPS; ++i)
        last = s.trav(warp, rsp, false);
      const uint64_t beats = WARPS * 16 / lanes;
      EXPECT_EQ(last, beats - 1 + 2 + 5 + 1);
      const double rays_per_cycle = static_cast<double>(WARPS * 16) / static_cast<double>(beats);
      EXPECT_DOUBLE_EQ(rays_per_cycle, lanes);
    });
  }
}

TEST(GrugUnit, MissStallsForTheMemoryLatencySeenOverTheBus) {
  Bench bench;
  // What a 64-byte line read costs on an identical memory, unloaded.
  vp::Memory probe("probe", memory_params());
  Probe prober("prober");
  prober.out.bind(probe.in);
  uint64_t line_cycles = 0;
  bench.run([&](Stimulus& s) {
    tlm::tlm_generic_payload gp;
    uint8_t line[64];
    gp.set_command(tlm::TLM_READ_COMMAND);
    gp.set_address(HASH_BASE);
    gp.set_data_ptr(line);
    gp.set_data_length(64);
    gp.set_streaming_width(64);
    sc_time d = sc_core::SC_ZERO_TIME;
    prober.out->b_transport(gp, d);
    line_cycles = static_cast<uint64_t>(d / CYCLE);

    s.configure();
    grug::TravResponse rsp;
    const auto req = make_request({{0.1f, 0.1f, 0.1f}});
    const uint64_t cold = s.trav(req, rsp);
    EXPECT_EQ(cold, 2u + 5u + line_cycles + 1u);
    EXPECT_EQ(s.read(rdl::PERF_STALL_CYCLES_OFFSET), line_cycles);
    EXPECT_EQ(s.read(rdl::PERF_CACHE_MISSES_OFFSET), 1u);
    // A second miss in the same beat waits behind the first (blocking cache).
    const auto two = make_request({{-0.9f, -0.9f, -0.9f}, {0.9f, 0.9f, 0.9f}});
    const uint64_t both = s.trav(two, rsp);
    EXPECT_EQ(both, 2u + 5u + 2 * line_cycles + 1u);
    // A request issued while the pipeline is stalled waits for the stall.
    const auto far = make_request({{-0.7f, 0.7f, -0.7f}});
    const auto near = make_request({{0.1f, 0.1f, 0.1f}});
    s.trav(far, rsp, false);
    EXPECT_EQ(s.trav(near, rsp), 1u + line_cycles + 2u + 5u + 1u);
  });
  EXPECT_EQ(line_cycles, MEMORY_LATENCY + 7u); // 8 beats of 8 bytes in one module
}

TEST(GrugUnit, NonBlockingMissesOverlapAndMerge) {
  grug::GrugUnitParams params;
  params.mshrs = 4;
  Bench bench(params);
  bench.run([&](Stimulus& s) {
    s.configure();
    grug::TravResponse rsp;
    // Two lines in different memory modules: fetched in parallel.
    const auto two = make_request({{-0.9f, -0.9f, -0.9f}, {0.9f, 0.9f, 0.9f}});
    const uint64_t both = s.trav(two, rsp);
    EXPECT_EQ(both, 2u + 5u + MEMORY_LATENCY + 7u + 1u);
    EXPECT_EQ(s.read(rdl::PERF_STALL_CYCLES_OFFSET), 0u);
    // A second request to a line still in flight merges instead of fetching again.
    const auto a = make_request({{0.3f, 0.3f, 0.3f}});
    s.trav(a, rsp, false);
    const uint64_t merged = s.trav(a, rsp);
    EXPECT_EQ(merged, 1u + 2u + 5u + MEMORY_LATENCY + 7u);
    EXPECT_EQ(bench.unit.cache().misses(), 3u);
  });
}

TEST(GrugUnit, HitMissSequenceEqualsReferenceModel) {
  grug::GrugUnitParams params;
  params.cache.size_bytes = 4096; // small, so the random rays evict
  params.cache.ways = 2;
  Bench bench(params);
  bench.run([&](Stimulus& s) {
    s.configure(7, 2);
    EXPECT_EQ(s.read(rdl::CACHE_SIZE_OFFSET), 4096u); // the configured geometry
    EXPECT_EQ(s.read(rdl::CACHE_WAYS_OFFSET), 2u);
    grug_test::ReferenceCache reference(4096, 2, 64, grug::Replacement::LRU, 1);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    uint64_t ref_hits = 0;
    uint64_t ref_misses = 0;
    for (int round = 0; round < 200; ++round) {
      std::vector<std::array<float, 3>> points;
      // Coherent warps: 16 points near one spot.
      const std::array<float, 3> centre{unit(rng) * 0.9f, unit(rng) * 0.9f, unit(rng) * 0.9f};
      for (int lane = 0; lane < 16; ++lane)
        points.push_back({centre[0] + unit(rng) * 0.05f, centre[1] + unit(rng) * 0.05f,
                          centre[2] + unit(rng) * 0.05f});
      grug::TravResponse rsp;
      s.trav(make_request(points), rsp);
      for (const auto& p : points) {
        const uint32_t cell = grug::hash_point(p[0], p[1], p[2], grug::GridSize(7)).cell;
        (reference.access(HASH_BASE + uint64_t{cell} * 2) ? ref_hits : ref_misses) += 1;
      }
      ASSERT_EQ(s.read(rdl::PERF_CACHE_HITS_OFFSET), ref_hits) << "after request " << round;
      ASSERT_EQ(s.read(rdl::PERF_CACHE_MISSES_OFFSET), ref_misses) << "after request " << round;
    }
    EXPECT_GT(ref_hits, 0u);
    EXPECT_GT(ref_misses, 200u);
  });
}

TEST(GrugUnit, BusErrorOnMissFetchGivesNoGroupAndFlag) {
  Bench bench;
  bench.run([&](Stimulus& s) {
    s.write(rdl::INT_ENABLE_OFFSET, rdl::INT_ENABLE_BUS_ERROR_MASK);
    s.write(rdl::CONFIG_OFFSET, 7u | 2u << rdl::CONFIG_ENTRY_BYTES_LSB);
    s.write(rdl::HASH_TABLE_BASE_OFFSET, 0x7000'0000u); // beyond the 256 MiB memory
    s.write(rdl::GROUP_TABLE_BASE_OFFSET, static_cast<uint32_t>(GROUP_BASE));
    s.write(rdl::CTRL_OFFSET, rdl::CTRL_ENABLE_MASK);
    grug::TravResponse rsp;
    s.trav(make_request({{0.0f, 0.0f, 0.0f}}), rsp);
    EXPECT_EQ(rsp.group[0], GRUG_INSN_NO_GROUP);
    EXPECT_EQ(s.read(rdl::ERROR_OFFSET), rdl::ERROR_BUS_ERROR_MASK);
    EXPECT_TRUE(bench.irq.read());
    EXPECT_FALSE(bench.unit.cache().contains(0x7000'0000u));
  });
}

TEST(GrugUnit, DisabledUnitAnswersNoGroup) {
  Bench bench;
  bench.run([&](Stimulus& s) {
    grug::TravResponse rsp;
    rsp.group[0] = 0x1234;
    s.trav(make_request({{0.0f, 0.0f, 0.0f}}), rsp);
    EXPECT_EQ(rsp.group[0], GRUG_INSN_NO_GROUP);
    EXPECT_EQ(s.read(rdl::PERF_REQUESTS_OFFSET), 0u);
  });
}

TEST(GrugUnit, InvalidateForcesMisses) {
  Bench bench;
  bench.run([&](Stimulus& s) {
    s.configure();
    grug::TravResponse rsp;
    const auto req = make_request({{0.5f, 0.5f, 0.5f}});
    s.trav(req, rsp);
    s.trav(req, rsp);
    EXPECT_EQ(s.read(rdl::PERF_CACHE_MISSES_OFFSET), 1u);
    s.write(rdl::CACHE_CTRL_OFFSET, rdl::CACHE_CTRL_INVALIDATE_MASK);
    s.trav(req, rsp);
    EXPECT_EQ(s.read(rdl::PERF_CACHE_MISSES_OFFSET), 2u);
    EXPECT_EQ(s.read(rdl::PERF_CACHE_HITS_OFFSET), 1u);
  });
}

/// A 16-lane warp of one point (one cache line), issued by core `source`.
grug::TravRequest warp_from(uint32_t source) {
  grug::TravRequest r = make_request(std::vector<std::array<float, 3>>(16, {0.1f, 0.1f, 0.1f}));
  r.source = source;
  return r;
}

/// The hash-table line `warp_from` reads.
uint64_t warp_line() {
  const uint32_t cell = grug::hash_point(0.1f, 0.1f, 0.1f, grug::GridSize(7)).cell;
  return (HASH_BASE + uint64_t{cell} * 2) & ~uint64_t{63};
}

grug::GrugUnitParams four_lanes(grug::GrugInstances instances) {
  grug::GrugUnitParams params;
  params.lanes = 4; // a 16-lane warp holds the pipeline for 4 cycles
  params.instances = instances;
  return params;
}

TEST(GrugUnit, PerCoreInstancesHaveTheirOwnCacheAndPipeline) {
  Bench bench(four_lanes(grug::GrugInstances::PER_CORE));
  bench.run([&](Stimulus& s) {
    s.configure();
    EXPECT_EQ(bench.unit.instances(), 0u); // created on each core's first request
    grug::TravResponse rsp;
    const uint64_t cold0 = s.trav(warp_from(0), rsp);
    EXPECT_EQ(s.read(rdl::PERF_CACHE_MISSES_OFFSET), 1u);
    // The line core 0 fetched is a miss again for core 1: its own cache.
    const uint64_t cold1 = s.trav(warp_from(1), rsp);
    EXPECT_EQ(cold1, cold0);
    EXPECT_EQ(s.read(rdl::PERF_CACHE_MISSES_OFFSET), 2u);
    EXPECT_EQ(bench.unit.instances(), 2u);
    EXPECT_TRUE(bench.unit.cache(0).contains(warp_line()));
    EXPECT_TRUE(bench.unit.cache(1).contains(warp_line()));
    EXPECT_NE(&bench.unit.cache(0), &bench.unit.cache(1));
    EXPECT_THROW(bench.unit.cache(2), std::out_of_range);
    EXPECT_EQ(rsp.group[15], expected_group(0.1f, 0.1f, 0.1f, 7, 2));
    // Warm, one core alone: 4 beats, then the pipeline and the hit.
    const uint64_t alone = s.trav(warp_from(0), rsp);
    EXPECT_EQ(alone, 16u / 4u - 1u + 2u + 5u + 1u);
    // Two cores issuing in the same cycle proceed in parallel.
    const uint64_t first = s.trav(warp_from(0), rsp, false);
    const uint64_t second = s.trav(warp_from(1), rsp);
    EXPECT_EQ(first, alone);
    EXPECT_EQ(second, alone);
    EXPECT_EQ(s.read(rdl::PERF_REQUESTS_OFFSET), 5u); // summed over the instances
    EXPECT_EQ(s.read(rdl::PERF_CACHE_HITS_OFFSET), 5u * 16u - 2u);
  });
  const nlohmann::json stats = bench.stats.to_json();
  EXPECT_EQ(stats.at("bench.grug.instances").at("value"), 2.0);
  EXPECT_EQ(stats.at("bench.grug.requests").at("value"), 5u);
  EXPECT_EQ(stats.at("bench.grug.cache.misses").at("value"), 2u);
}

TEST(GrugUnit, SharedInstanceServesEveryCoreOnOnePipeline) {
  Bench bench(four_lanes(grug::GrugInstances::SHARED));
  bench.run([&](Stimulus& s) {
    s.configure();
    EXPECT_EQ(bench.unit.instances(), 1u);
    grug::TravResponse rsp;
    s.trav(warp_from(0), rsp);
    // Core 1 hits the line core 0 fetched.
    const uint64_t hit = s.trav(warp_from(1), rsp);
    EXPECT_EQ(hit, 16u / 4u - 1u + 2u + 5u + 1u);
    EXPECT_EQ(s.read(rdl::PERF_CACHE_MISSES_OFFSET), 1u);
    EXPECT_EQ(s.read(rdl::PERF_CACHE_HITS_OFFSET), 2u * 16u - 1u);
    EXPECT_EQ(&bench.unit.cache(0), &bench.unit.cache(1));
    // Two cores issuing in the same cycle serialise: the second waits for the first's beats.
    const uint64_t first = s.trav(warp_from(0), rsp, false);
    const uint64_t second = s.trav(warp_from(1), rsp);
    EXPECT_EQ(first, hit);
    EXPECT_EQ(second, hit + 16u / 4u);
    EXPECT_EQ(bench.unit.instances(), 1u);
  });
  EXPECT_EQ(bench.stats.to_json().at("bench.grug.instances").at("value"), 1.0);
}

TEST(GrugUnit, InvalidateAndSoftResetClearEveryInstance) {
  Bench bench(four_lanes(grug::GrugInstances::PER_CORE));
  bench.run([&](Stimulus& s) {
    s.configure();
    grug::TravResponse rsp;
    const std::vector<uint32_t> sources{0, 1, 5}; // sparse core ids
    for (uint32_t source : sources)
      s.trav(warp_from(source), rsp);
    EXPECT_EQ(s.read(rdl::PERF_CACHE_MISSES_OFFSET), 3u);
    s.write(rdl::CACHE_CTRL_OFFSET, rdl::CACHE_CTRL_INVALIDATE_MASK);
    for (uint32_t source : sources)
      EXPECT_FALSE(bench.unit.cache(source).contains(warp_line())) << "core " << source;
    for (uint32_t source : sources)
      s.trav(warp_from(source), rsp);
    EXPECT_EQ(s.read(rdl::PERF_CACHE_MISSES_OFFSET), 6u);
    EXPECT_EQ(bench.unit.instances(), 3u);

    // STATUS.BUSY follows every instance: a miss in flight on core 5's alone sets it.
    s.write(rdl::CACHE_CTRL_OFFSET, rdl::CACHE_CTRL_INVALIDATE_MASK);
    sc_time delay = sc_core::SC_ZERO_TIME;
    s.trav_port->trav(warp_from(5), rsp, delay);
    EXPECT_NE(s.read(rdl::STATUS_OFFSET) & rdl::STATUS_BUSY_MASK, 0u);
    sc_core::wait(delay);
    EXPECT_EQ(s.read(rdl::STATUS_OFFSET) & rdl::STATUS_BUSY_MASK, 0u);

    // A soft reset invalidates every instance too.
    EXPECT_TRUE(bench.unit.cache(5).contains(warp_line()));
    s.write(rdl::CTRL_OFFSET, rdl::CTRL_ENABLE_MASK | rdl::CTRL_SOFT_RESET_MASK);
    for (uint32_t source : sources)
      EXPECT_FALSE(bench.unit.cache(source).contains(warp_line())) << "core " << source;
  });
}

TEST(GrugUnit, PerCoreRefusesASourceBeyondTheInstanceLimit) {
  Bench bench(four_lanes(grug::GrugInstances::PER_CORE));
  bench.run([&](Stimulus& s) {
    s.configure();
    grug::TravResponse rsp;
    try {
      s.trav(warp_from(grug::GRUG_MAX_INSTANCES), rsp);
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("source"), std::string::npos) << e.what();
    }
    EXPECT_EQ(bench.unit.instances(), 0u);
    s.trav(warp_from(grug::GRUG_MAX_INSTANCES - 1), rsp);
    EXPECT_EQ(bench.unit.instances(), 1u);
  });
}

TEST(GrugUnit, InstancesKeyDefaultsToPerCore) {
  EXPECT_EQ(grug::GrugUnitParams{}.instances, grug::GrugInstances::PER_CORE);
  vp::Config defaults;
  EXPECT_EQ(grug::GrugUnitParams::from_config(defaults, CYCLE).instances,
            grug::GrugInstances::PER_CORE);
  vp::Config shared;
  shared.set_from_string("grug.instances=shared");
  EXPECT_EQ(grug::GrugUnitParams::from_config(shared, CYCLE).instances,
            grug::GrugInstances::SHARED);
  EXPECT_NO_THROW(shared.check_unused());
  vp::Config bad;
  bad.set_from_string("grug.instances=private");
  try {
    grug::GrugUnitParams::from_config(bad, CYCLE);
    ADD_FAILURE() << "no exception";
  } catch (const vp::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("grug.instances"), std::string::npos) << e.what();
  }
}

TEST(GrugUnit, MalformedRequestThrowsNamingTheField) {
  Bench bench;
  bench.run([&](Stimulus& s) {
    s.configure();
    grug::TravRequest r;
    r.lane_count = 4;
    r.active_mask = 0x10;
    grug::TravResponse rsp;
    try {
      s.trav(r, rsp);
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("active_mask"), std::string::npos) << e.what();
    }
    r.lane_count = 33;
    EXPECT_THROW(s.trav(r, rsp), std::invalid_argument);
  });
}

TEST(GrugUnit, ParamsFromConfigKeys) {
  vp::Config config;
  config.set_from_string("grug.lanes=4");
  config.set_from_string("grug.cache.size=32768");
  config.set_from_string("grug.cache.replacement=fifo");
  const grug::GrugUnitParams p = grug::GrugUnitParams::from_config(config, CYCLE);
  EXPECT_EQ(p.lanes, 4u);
  EXPECT_EQ(p.cache.size_bytes, 32768u);
  EXPECT_EQ(p.cache.replacement, grug::Replacement::FIFO);
  EXPECT_EQ(p.cache.ways, 2u);
  EXPECT_NO_THROW(config.check_unused());

  vp::Config bad;
  bad.set_from_string("grug.lanes=0");
  try {
    grug::GrugUnitParams::from_config(bad, CYCLE);
    ADD_FAILURE() << "no exception";
  } catch (const vp::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("grug.lanes"), std::string::npos) << e.what();
  }
  vp::Config geometry;
  geometry.set_from_string("grug.cache.ways=3");
  EXPECT_THROW(grug::GrugUnitParams::from_config(geometry, CYCLE), vp::ConfigError);
}

TEST(GrugUnit, BadParamsThrowNamingTheUnit) {
  grug::GrugUnitParams params;
  params.lanes = 0;
  try {
    grug::GrugUnit unit("bad", params);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lanes"), std::string::npos) << e.what();
  }
}

} // namespace
