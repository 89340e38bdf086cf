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
