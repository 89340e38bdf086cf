// Every float32 in [-1, 1] (2 * 0x3F800001 patterns, -0.0 included) through the GrUG hash for
// the 128, 256 and 512 grids, against the exact integer reference. Label `full`.

#include "models/grug_core/grug_hash.h"
#include "tests/grug_core/hash_reference.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

namespace {

constexpr uint32_t ONE_BITS = 0x3F800000u;
constexpr uint32_t SIGN = 0x80000000u;

struct Mismatch {
  uint32_t bits;
  unsigned grid_log2;
  uint32_t got;
  uint32_t want;
};

TEST(GrugHashExhaustive, EveryFloatInUnitRangeMatchesExactFloor) {
  const grug::GridSize grids[] = {grug::GridSize(7), grug::GridSize(8), grug::GridSize(9)};
  const unsigned threads = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  // Work split into chunks of magnitudes; each chunk checks both signs.
  constexpr uint32_t CHUNK = 1u << 20;
  const uint32_t chunks = (ONE_BITS + CHUNK) / CHUNK; // magnitudes 0..ONE_BITS inclusive
  std::atomic<uint32_t> next_chunk{0};
  std::atomic<uint64_t> checked{0};
  std::mutex mismatches_lock;
  std::vector<Mismatch> mismatches;

  const auto start = std::chrono::steady_clock::now();
  const auto worker = [&] {
    uint64_t local_checked = 0;
    for (uint32_t c = next_chunk++; c < chunks; c = next_chunk++) {
      const uint32_t lo = c * CHUNK;
      const uint32_t hi = std::min(ONE_BITS, lo + CHUNK - 1);
      for (uint32_t mag = lo;; ++mag) {
        for (uint32_t bits : {mag, mag | SIGN}) {
          for (const grug::GridSize& grid : grids) {
            const grug::AxisHash got = grug::hash_axis(bits, grid);
            const uint32_t want = grug_test::reference_cell(bits, grid.cells_per_axis());
            if (got.index != want || got.errors != grug::HASH_OK) {
              std::lock_guard<std::mutex> guard(mismatches_lock);
              if (mismatches.size() < 20)
                mismatches.push_back({bits, grid.log2(), got.index, want});
            }
          }
          local_checked += 1;
        }
        if (mag == hi)
          break;
      }
    }
    checked += local_checked;
  };
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t)
    pool.emplace_back(worker);
  for (std::thread& t : pool)
    t.join();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("checked %llu floats x 3 grids on %u threads in %.1f s\n",
              static_cast<unsigned long long>(checked.load()), threads, seconds);

  EXPECT_EQ(checked.load(), 2ull * (ONE_BITS + 1ull));
  for (const Mismatch& m : mismatches)
    ADD_FAILURE() << "bits 0x" << std::hex << m.bits << std::dec << " grid " << (1u << m.grid_log2)
                  << ": hash " << m.got << ", exact " << m.want;
  EXPECT_TRUE(mismatches.empty());
}

} // namespace
