#include "tlm/reservation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

using vp::ReservationTimeline;

TEST(ReservationTimeline, InOrderArrivalsAreFirstComeFirstServed) {
  ReservationTimeline t;
  auto a = t.reserve(10, 4);
  auto b = t.reserve(11, 4);
  auto c = t.reserve(30, 2);
  EXPECT_EQ(a.first, 10u);
  EXPECT_EQ(a.end, 14u);
  EXPECT_EQ(b.first, 14u);
  EXPECT_EQ(b.end, 18u);
  EXPECT_EQ(c.first, 30u);
  EXPECT_EQ(c.end, 32u);
  EXPECT_EQ(t.busy_cycles(), 10u);
  EXPECT_EQ(t.live_intervals(), 2u); // [10,18) and [30,32)
}

TEST(ReservationTimeline, EarlyRequestArrivingLateFindsItsGap) {
  ReservationTimeline t;
  t.reserve(100, 8); // a later-timestamped request arrives first
  auto early = t.reserve(20, 8);
  EXPECT_EQ(early.first, 20u);
  EXPECT_EQ(early.end, 28u);
  EXPECT_FALSE(t.busy(28));
  EXPECT_TRUE(t.busy(100));
}

TEST(ReservationTimeline, SplitsAcrossGapsAndMerges) {
  ReservationTimeline t;
  t.reserve(10, 5);          // [10,15)
  t.reserve(20, 5);          // [20,25)
  auto g = t.reserve(8, 10); // takes 8,9 then 15..19 then 25..27
  EXPECT_EQ(g.first, 8u);
  EXPECT_EQ(g.end, 28u);
  EXPECT_EQ(t.live_intervals(), 1u);
  EXPECT_TRUE(t.busy(8));
  EXPECT_TRUE(t.busy(27));
  EXPECT_FALSE(t.busy(28));
}

// A contiguous reservation skips gaps too short for it (a DRAM activation is never split).
TEST(ReservationTimeline, ContiguousReservationTakesTheFirstGapThatHoldsIt) {
  ReservationTimeline t;
  t.reserve(10, 5);                    // [10,15)
  t.reserve(18, 5);                    // [18,23)
  t.reserve(26, 2);                    // [26,28)
  auto g = t.reserve_contiguous(8, 3); // 8..9 is too short; 15..17 holds it
  EXPECT_EQ(g.first, 15u);
  EXPECT_EQ(g.end, 18u);
  auto fits = t.reserve_contiguous(0, 8); // before the first interval
  EXPECT_EQ(fits.first, 0u);
  EXPECT_EQ(fits.end, 8u);
  auto after = t.reserve_contiguous(12, 4); // 12 is busy up to 23, and 23..25 is too short
  EXPECT_EQ(after.first, 28u);
  EXPECT_EQ(after.end, 32u);
  auto late = t.reserve_contiguous(100, 2); // past the last interval
  EXPECT_EQ(late.first, 100u);
  EXPECT_EQ(t.busy_cycles(), 5u + 5 + 2 + 3 + 8 + 4 + 2);
  auto none = t.reserve_contiguous(40, 0);
  EXPECT_EQ(none.first, none.end);
}

TEST(ReservationTimeline, BusyCyclesDoNotDependOnArrivalOrder) {
  struct Req {
    uint64_t t;
    uint64_t n;
  };
  std::mt19937_64 rng(7);
  std::vector<Req> reqs;
  reqs.reserve(400);
  for (int i = 0; i < 400; ++i)
    reqs.push_back({rng() % 2000, 1 + rng() % 16});
  auto busy_set = [](const std::vector<Req>& order) {
    ReservationTimeline t;
    for (const Req& r : order)
      t.reserve(r.t, r.n);
    std::vector<bool> busy(6000);
    for (uint64_t c = 0; c < busy.size(); ++c)
      busy[c] = t.busy(c);
    return busy;
  };
  auto sorted = reqs;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const Req& a, const Req& b) { return a.t < b.t; });
  const auto reference = busy_set(sorted);
  for (int trial = 0; trial < 5; ++trial) {
    std::shuffle(reqs.begin(), reqs.end(), rng);
    EXPECT_EQ(busy_set(reqs), reference) << "trial " << trial;
  }
}

TEST(ReservationTimeline, PruningBoundsMemoryAndClampsLateRequests) {
  ReservationTimeline t;
  for (uint64_t i = 0; i < 100000; ++i) {
    t.prune(i * 10);
    t.reserve(i * 10 + 1, 2); // leaves a gap each time: one interval per request
  }
  EXPECT_LE(t.live_intervals(), 2u);
  EXPECT_EQ(t.clamped(), 0u);
  auto g = t.reserve(5, 1);    // before the horizon: clamped to it
  EXPECT_EQ(g.first, 999990u); // the free cycle just before the last interval
  EXPECT_EQ(t.clamped(), 1u);
}

TEST(ReservationTimeline, CapFillsTheEarliestGap) {
  ReservationTimeline t(4);
  for (uint64_t i = 0; i < 6; ++i)
    t.reserve(i * 10, 1); // [0,1) [10,11) ... [50,51)
  EXPECT_EQ(t.live_intervals(), 4u);
  EXPECT_EQ(t.filled_cycles(), 18u); // gaps [1,10) and [11,20) filled
  EXPECT_TRUE(t.busy(5));
  EXPECT_FALSE(t.busy(35));
}

namespace {

/// The documented semantics on a bitmap of cycles, to check ReservationTimeline against: a
/// reservation takes the first free cycles at or after max(earliest, horizon); the live
/// intervals are the maximal busy runs ending after the horizon; above the cap the gap
/// between the first two is filled.
class SpecTimeline {
public:
  explicit SpecTimeline(size_t max_intervals) : m_cap(max_intervals) {}

  ReservationTimeline::Grant reserve(uint64_t earliest, uint64_t cycles) {
    if (earliest < m_horizon) {
      earliest = m_horizon;
      ++m_clamped;
    }
    if (cycles == 0)
      return {earliest, earliest};
    m_busy += cycles;
    uint64_t c = earliest;
    uint64_t first = 0;
    for (uint64_t taken = 0; taken < cycles; ++c) {
      if (busy_bit(c))
        continue;
      if (taken++ == 0)
        first = c;
      set(c);
    }
    for (auto runs = live_runs(); runs.size() > m_cap; runs = live_runs()) {
      for (uint64_t g = runs[0].end; g < runs[1].first; ++g)
        set(g);
      m_filled += runs[1].first - runs[0].end;
    }
    return {first, c};
  }
  void prune(uint64_t horizon) { m_horizon = std::max(m_horizon, horizon); }
  void clear() { *this = SpecTimeline(m_cap); }

  /// Maximal busy runs that end after the horizon, in order.
  std::vector<ReservationTimeline::Grant> live_runs() const {
    std::vector<ReservationTimeline::Grant> runs;
    uint64_t c = m_horizon;
    while (c > 0 && busy_bit(c) && busy_bit(c - 1))
      --c;
    while (c < m_bits.size()) {
      if (!busy_bit(c)) {
        ++c;
        continue;
      }
      const uint64_t start = c;
      while (busy_bit(c))
        ++c;
      if (c > m_horizon)
        runs.push_back({start, c});
    }
    return runs;
  }
  bool busy_bit(uint64_t c) const { return c < m_bits.size() && m_bits[c]; }
  uint64_t horizon() const { return m_horizon; }
  uint64_t busy_cycles() const { return m_busy; }
  uint64_t filled_cycles() const { return m_filled; }
  uint64_t clamped() const { return m_clamped; }

private:
  void set(uint64_t c) {
    if (c >= m_bits.size())
      m_bits.resize(c + 4096, false);
    m_bits[c] = true;
  }

  size_t m_cap;
  std::vector<bool> m_bits;
  uint64_t m_horizon = 0;
  uint64_t m_busy = 0;
  uint64_t m_filled = 0;
  uint64_t m_clamped = 0;
};

/// Requests like those of temporally decoupled initiators: `sources` initiators, each
/// issuing in time order within a quantum of `quantum` cycles, one after the other; the
/// horizon follows the quantum.
struct Workload {
  unsigned sources;
  unsigned max_requests; // per initiator and quantum
  uint64_t quantum;
  uint64_t max_cycles; // per request, at least 1
  unsigned zero_percent;
  size_t cap;
};

void compare_with_spec(const Workload& w, uint64_t seed, unsigned quanta) {
  std::mt19937_64 rng(seed);
  ReservationTimeline t(w.cap);
  SpecTimeline spec(w.cap);
  uint64_t requests = 0;
  for (unsigned q = 0; q < quanta; ++q) {
    const uint64_t base = q * w.quantum;
    if (q > 0 && rng() % 50 == 0) {
      t.clear();
      spec.clear();
    }
    t.prune(base);
    spec.prune(base);
    for (unsigned s = 0; s < w.sources; ++s) {
      // A late initiator may still ask for a cycle before the horizon (clamped).
      uint64_t at = base - std::min<uint64_t>(base, rng() % 4);
      for (uint64_t n = rng() % (w.max_requests + 1); n > 0; --n) {
        at += rng() % (w.quantum / 4 + 1);
        const uint64_t cycles = rng() % 100 < w.zero_percent ? 0 : 1 + rng() % w.max_cycles;
        const auto got = t.reserve(at, cycles);
        const auto want = spec.reserve(at, cycles);
        ++requests;
        ASSERT_EQ(got.first, want.first) << "request " << requests << " at " << at;
        ASSERT_EQ(got.end, want.end) << "request " << requests << " at " << at;
        const auto runs = spec.live_runs();
        ASSERT_EQ(t.live_intervals(), runs.size()) << "request " << requests;
        ASSERT_EQ(t.last_end(), runs.empty() ? 0 : runs.back().end) << "request " << requests;
      }
    }
    ASSERT_EQ(t.busy_cycles(), spec.busy_cycles());
    ASSERT_EQ(t.filled_cycles(), spec.filled_cycles());
    ASSERT_EQ(t.clamped(), spec.clamped());
    for (uint64_t c = spec.horizon(); c < t.last_end() + 2; ++c)
      ASSERT_EQ(t.busy(c), spec.busy_bit(c)) << "cycle " << c << " after quantum " << q;
  }
}

} // namespace

TEST(ReservationTimeline, DecoupledSingleBeatRequestsMatchTheSpecification) {
  // The bus of the SIMT cluster: one-beat requests of 30 initiators a quantum apart.
  for (uint64_t seed = 1; seed <= 3; ++seed)
    compare_with_spec({30, 3, 64, 1, 0, 4096}, seed, 200);
}

TEST(ReservationTimeline, DecoupledMultiBeatRequestsMatchTheSpecification) {
  // Memory modules: multi-beat requests, a few of no cycles, a saturated resource.
  for (uint64_t seed = 11; seed <= 13; ++seed)
    compare_with_spec({8, 2, 128, 16, 5, 4096}, seed, 200);
}

TEST(ReservationTimeline, CappedTimelinesMatchTheSpecification) {
  // A small cap: gaps are filled on most reservations, in and out of order.
  for (uint64_t seed = 21; seed <= 23; ++seed) {
    compare_with_spec({6, 4, 128, 4, 0, 2}, seed, 100);
    compare_with_spec({6, 4, 128, 6, 10, 5}, seed, 100);
  }
}
