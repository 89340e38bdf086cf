/// The GrUG unit outside the platform, built against the installed grugsim package
/// (docs/package.md). This sc_main wires the unit, a router and global memory itself and drives
/// them from an initiator of its own: it writes a hand-made scene into memory through the
/// router, programs the unit's registers, issues one warp-wide trav request and checks every
/// lane's group, reading the group records back through the router. Exit status 0 when every
/// check passes, 1 otherwise.
///
/// The scene: the [-1, 1] cube cut into its eight octants, one group per octant, group index
/// (x >= 0) << 2 | (y >= 0) << 1 | (z >= 0), on a 128^3 grid with 2-byte hash entries.

#include "firmware/include/grug_insn.h"    // GRUG_INSN_NO_GROUP
#include "firmware/include/grug_layout.h"  // GrugGroup
#include "firmware/include/platform_map.h" // the platform's addresses, reused here
#include "models/grug/generated/grug_regs.h"
#include "models/grug/grug_unit.h"
#include "tlm/memory.h"
#include "tlm/router.h"
#include "tlm/stats.h"

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace {

namespace rdl = grug::grug_regs;

constexpr unsigned GRID_LOG2 = 7; // 128 cells per axis
constexpr uint32_t ENTRY_BYTES = 2;
constexpr uint32_t MEMORY_BYTES = 16u << 20;
constexpr uint32_t HASH_BASE = PLATFORM_DRAM_BASE + 0x0010'0000u;
constexpr uint32_t GROUP_BASE = PLATFORM_DRAM_BASE + 0x0080'0000u;
constexpr uint32_t CHUNK_BYTES = 4096; // bytes per bus write while the tables are loaded

uint32_t octant(bool x, bool y, bool z) {
  return uint32_t{x} << 2 | uint32_t{y} << 1 | uint32_t{z};
}

struct TestRay {
  float origin[3];
  float direction[3];
  float tmin;
};

/// The lanes of the request: points in four octants, two of them projected (o + tmin d); one
/// outside the cube, which the hash clamps to the edge cell (ERROR.RANGE); one at infinity,
/// which gets no group (ERROR.NAN_INF).
const TestRay RAYS[] = {
    {{0.5f, 0.5f, 0.5f}, {0, 0, 1}, 0.0f},        {{-0.5f, 0.25f, -0.75f}, {1, 0, 0}, 0.0f},
    {{-0.9f, -0.9f, -0.9f}, {1, 1, 1}, 1.5f},     {{0.25f, -0.5f, 0.5f}, {0, 1, 0}, 0.25f},
    {{-0.25f, -0.25f, -0.25f}, {0, 0, -1}, 0.5f}, {{2.0f, 0.0f, -0.5f}, {1, 0, 0}, 0.0f},
    {{0.0f, INFINITY, 0.0f}, {1, 0, 0}, 0.0f},
};
constexpr uint32_t LANES = sizeof RAYS / sizeof RAYS[0];

/// The test's initiator on the router: loads the scene, programs the unit, issues the request.
class Driver : public sc_core::sc_module {
private:
  int m_failures = 0;

  bool access(tlm::tlm_command command, uint32_t address, void* data, uint32_t bytes) {
    tlm::tlm_generic_payload tx;
    tx.set_command(command);
    tx.set_address(address);
    tx.set_data_ptr(static_cast<unsigned char*>(data));
    tx.set_data_length(bytes);
    tx.set_streaming_width(bytes);
    tx.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
    bus->b_transport(tx, delay);
    wait(delay);
    return tx.is_response_ok();
  }
  uint32_t read_reg(uint32_t offset) {
    uint32_t value = 0;
    check(access(tlm::TLM_READ_COMMAND, PLATFORM_GRUG_REGS_BASE + offset, &value, 4),
          "register read answered OK");
    return value;
  }
  void write_reg(uint32_t offset, uint32_t value) {
    check(access(tlm::TLM_WRITE_COMMAND, PLATFORM_GRUG_REGS_BASE + offset, &value, 4),
          "register write answered OK");
  }
  void check(bool ok, const char* what) {
    if (!ok) {
      ++m_failures;
      std::printf("FAILED: %s\n", what);
    }
  }

  /// The hash table (one 2-byte group index per cell, cell id ix << 14 | iy << 7 | iz) and the
  /// group table (each octant's box; tri_count tags the record with its group index + 1).
  void load_scene() {
    const uint32_t n = 1u << GRID_LOG2, half = n / 2;
    std::vector<uint16_t> table(size_t{n} * n * n);
    for (uint32_t cell = 0; cell < table.size(); ++cell) {
      const uint32_t ix = cell >> (2 * GRID_LOG2), iy = (cell >> GRID_LOG2) & (n - 1),
                     iz = cell & (n - 1);
      table[cell] = static_cast<uint16_t>(octant(ix >= half, iy >= half, iz >= half));
    }
    auto* bytes = reinterpret_cast<unsigned char*>(table.data());
    const uint32_t size = static_cast<uint32_t>(table.size() * ENTRY_BYTES);
    for (uint32_t at = 0; at < size; at += CHUNK_BYTES)
      check(access(tlm::TLM_WRITE_COMMAND, HASH_BASE + at, bytes + at, CHUNK_BYTES),
            "hash table write answered OK");
    GrugGroup groups[8] = {};
    for (uint32_t g = 0; g < 8; ++g) {
      for (int axis = 0; axis < 3; ++axis) {
        const bool positive = (g >> (2 - axis) & 1u) != 0;
        groups[g].lo[axis] = positive ? 0.0f : -1.0f;
        groups[g].hi[axis] = positive ? 1.0f : 0.0f;
      }
      groups[g].tri_count = g + 1;
    }
    check(access(tlm::TLM_WRITE_COMMAND, GROUP_BASE, groups, sizeof groups),
          "group table write answered OK");
    std::printf("scene: %u-byte hash table at 0x%08x, 8 groups at 0x%08x\n", size, HASH_BASE,
                GROUP_BASE);
  }

  void run() {
    // The unit's identity, as a driver's self-check reads it.
    const uint32_t id = read_reg(rdl::ID_OFFSET);
    const uint32_t version = read_reg(rdl::VERSION_OFFSET);
    std::printf("GrUG unit: ID 0x%08x, version %u.%u\n", id, version >> rdl::VERSION_MAJOR_LSB,
                version & rdl::VERSION_MINOR_MASK);
    check(id == rdl::ID_RESET, "ID reads 'GRUG'");

    load_scene();
    write_reg(rdl::CONFIG_OFFSET, GRID_LOG2 | ENTRY_BYTES << rdl::CONFIG_ENTRY_BYTES_LSB);
    write_reg(rdl::HASH_TABLE_BASE_OFFSET, HASH_BASE);
    write_reg(rdl::GROUP_TABLE_BASE_OFFSET, GROUP_BASE);
    write_reg(rdl::CTRL_OFFSET, rdl::CTRL_ENABLE_MASK);
    check((read_reg(rdl::STATUS_OFFSET) & rdl::STATUS_ENABLED_MASK) != 0, "STATUS.ENABLED");

    // One warp-wide request, as a SIMT core's grug.trav issues it.
    grug::TravRequest request;
    request.lane_count = 8;
    for (uint32_t lane = 0; lane < LANES; ++lane) {
      request.active_mask |= 1u << lane;
      for (int a = 0; a < 3; ++a) {
        request.ray[lane].origin[a] = RAYS[lane].origin[a];
        request.ray[lane].direction[a] = RAYS[lane].direction[a];
      }
      request.tmin[lane] = RAYS[lane].tmin;
    }
    grug::TravResponse response;
    sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
    trav->trav(request, response, delay);
    std::printf("trav: %u lanes answered after %.0f cycles\n", LANES,
                delay / sc_core::sc_time(1, sc_core::SC_NS));
    wait(delay);

    for (uint32_t lane = 0; lane < LANES; ++lane) {
      const TestRay& r = RAYS[lane];
      float p[3];
      bool finite = true, inside = true;
      for (int a = 0; a < 3; ++a) {
        p[a] = std::fma(r.direction[a], r.tmin, r.origin[a]); // the unit's fused projection
        finite = finite && std::isfinite(p[a]);
        inside = inside && std::fabs(p[a]) <= 1.0f;
      }
      const uint32_t group = response.group[lane];
      if (!finite) {
        std::printf("lane %u: p = (%g, %g, %g) -> no group\n", lane, p[0], p[1], p[2]);
        check(group == GRUG_INSN_NO_GROUP, "a point at infinity has no group");
        check(response.errors[lane] == grug::HASH_ERR_INFINITE, "the lane's error is INFINITE");
        continue;
      }
      // Outside the cube the hash clamps to the edge cell: still the point's octant.
      const uint32_t want = octant(p[0] >= 0, p[1] >= 0, p[2] >= 0);
      GrugGroup record = {};
      check(access(tlm::TLM_READ_COMMAND, group, &record, sizeof record),
            "group record read answered OK");
      std::printf("lane %u: p = (%g, %g, %g) -> cell 0x%06x, group %u at 0x%08x, box "
                  "[%g, %g] x [%g, %g] x [%g, %g]%s\n",
                  lane, p[0], p[1], p[2], response.cell[lane],
                  static_cast<uint32_t>((group - GROUP_BASE) / sizeof(GrugGroup)), group,
                  record.lo[0], record.hi[0], record.lo[1], record.hi[1], record.lo[2],
                  record.hi[2], inside ? "" : " (outside the cube: its edge cell)");
      check(group == GROUP_BASE + want * sizeof(GrugGroup), "the point's octant is its group");
      check(record.tri_count == want + 1, "the group record is the octant's");
      check(response.errors[lane] == (inside ? grug::HASH_OK : grug::HASH_ERR_RANGE),
            "the lane's error: RANGE outside the cube, none inside");
      for (int a = 0; a < 3 && inside; ++a)
        check(record.lo[a] <= p[a] && p[a] <= record.hi[a], "the group's box holds the point");
    }

    const uint32_t error = read_reg(rdl::ERROR_OFFSET);
    std::printf("counters: %u requests, %u rays, %u cache hits, %u misses; ERROR 0x%x\n",
                read_reg(rdl::PERF_REQUESTS_OFFSET), read_reg(rdl::PERF_RAYS_OFFSET),
                read_reg(rdl::PERF_CACHE_HITS_OFFSET), read_reg(rdl::PERF_CACHE_MISSES_OFFSET),
                error);
    check(error == (rdl::ERROR_RANGE_MASK | rdl::ERROR_NAN_INF_MASK),
          "ERROR.RANGE and ERROR.NAN_INF, from the last two lanes");
  }

public:
  tlm_utils::simple_initiator_socket<Driver> bus{"bus"};
  sc_core::sc_port<grug::TravIf> trav{"trav"};

  SC_HAS_PROCESS(Driver);
  explicit Driver(const sc_core::sc_module_name& name) : sc_core::sc_module(name) {
    SC_THREAD(run);
  }
  int failures() const { return m_failures; }
};

} // namespace

int sc_main(int, char*[]) {
  vp::StatGroup stats("example");
  vp::Router bus("bus", vp::Router::Params{}, &stats);
  vp::Memory::Params memory_params;
  memory_params.size = MEMORY_BYTES;
  vp::Memory memory("memory", memory_params, &stats);
  grug::GrugUnit unit("grug", grug::GrugUnitParams{}, &stats);
  Driver driver("driver");
  sc_core::sc_signal<bool> irq("irq");

  // The platform's map, in small: the unit's registers and global memory on the router; the
  // driver and the unit's line fetches are its initiators.
  bus.map("grug_regs", PLATFORM_GRUG_REGS_BASE, PLATFORM_MMIO_BLOCK_SIZE, unit.in);
  bus.map("memory", PLATFORM_DRAM_BASE, MEMORY_BYTES, memory.in);
  driver.bus.bind(bus.initiator_socket("driver"));
  unit.out.bind(bus.initiator_socket("grug"));
  driver.trav.bind(unit.trav_in);
  unit.irq.bind(irq);

  sc_core::sc_start();
  if (driver.failures() != 0) {
    std::printf("grug_unit_example: %d checks FAILED\n", driver.failures());
    return 1;
  }
  std::printf("grug_unit_example: passed\n");
  return 0;
}
