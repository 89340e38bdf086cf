// vp::Divider against the divide instruction, and Histogram::sample_integer() against
// Histogram::sample() (the hot-path forms the bus and the memory use per transaction).

#include "tlm/divider.h"
#include "tlm/stats.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace {

std::vector<uint64_t> dividends(uint64_t seed) {
  std::vector<uint64_t> v;
  for (uint64_t i = 0; i < 2000; ++i) {
    v.push_back(i);
    v.push_back(~uint64_t{0} - i);
    v.push_back((uint64_t{1} << 63) + i - 1000);
  }
  std::mt19937_64 rng(seed);
  for (int i = 0; i < 20000; ++i) {
    const uint64_t r = rng();
    v.push_back(r >> (rng() % 64));
  }
  return v;
}

TEST(Divider, MatchesDivisionForEveryDivisorShape) {
  const std::vector<uint64_t> ns = dividends(42);
  for (const uint64_t d :
       {uint64_t{1}, uint64_t{2}, uint64_t{3}, uint64_t{7}, uint64_t{8}, uint64_t{64},
        uint64_t{1000}, uint64_t{1000000}, uint64_t{12345678901}, uint64_t{1} << 32,
        uint64_t{1} << 63, (uint64_t{1} << 63) + 1, ~uint64_t{0}}) {
    const vp::Divider div(d);
    EXPECT_EQ(div.divisor(), d);
    for (const uint64_t n : ns) {
      ASSERT_EQ(div.quotient(n), n / d) << n << " / " << d;
      ASSERT_EQ(div.ceil_quotient(n), (n + d - 1) / d) << "ceil " << n << " / " << d;
    }
  }
}

/// Every field of the JSON entry, for comparing two histograms.
void expect_same(const vp::Histogram& a, const vp::Histogram& b) {
  EXPECT_EQ(a.to_json(), b.to_json());
  EXPECT_EQ(a.value_text(), b.value_text());
}

TEST(Histogram, SampleIntegerEqualsSample) {
  struct Shape {
    double width;
    size_t buckets;
    double lower;
  };
  // Integer shapes take the fast path; the others fall back to sample().
  for (const Shape& s : {Shape{4, 64, 0}, Shape{8, 64, 0}, Shape{1, 10, 5}, Shape{16, 3, 100},
                         Shape{3, 8, 0}, Shape{2.5, 8, 0}, Shape{4, 8, -2}, Shape{4, 8, 0.5}}) {
    vp::Histogram fast("h", "cycles", "queue", s.width, s.buckets, s.lower);
    vp::Histogram ref("h", "cycles", "queue", s.width, s.buckets, s.lower);
    std::mt19937_64 rng(7);
    for (int i = 0; i < 5000; ++i) {
      const uint64_t v = i < 300 ? uint64_t(i) : rng() % 600;
      fast.sample_integer(v);
      ref.sample(static_cast<double>(v));
    }
    fast.sample_integer(uint64_t{1} << 60); // beyond the exact range: sample()'s rounding
    ref.sample(static_cast<double>(uint64_t{1} << 60));
    EXPECT_GT(ref.overflow(), 0u);
    expect_same(fast, ref);
  }
}

TEST(Histogram, SampleIntegerFirstSampleSetsMinAndMax) {
  vp::Histogram h("h", "cycles", "first sample", 4, 4);
  h.sample_integer(9);
  EXPECT_EQ(h.min(), 9.0);
  EXPECT_EQ(h.max(), 9.0);
  h.sample_integer(2);
  h.sample_integer(30);
  EXPECT_EQ(h.min(), 2.0);
  EXPECT_EQ(h.max(), 30.0);
  EXPECT_EQ(h.count(), 3u);
  EXPECT_EQ(h.sum(), 41.0);
  EXPECT_EQ(h.buckets(), (std::vector<uint64_t>{1, 0, 1, 0}));
  EXPECT_EQ(h.overflow(), 1u);
  h.reset();
  h.sample_integer(5);
  EXPECT_EQ(h.min(), 5.0);
  EXPECT_EQ(h.buckets(), (std::vector<uint64_t>{0, 1, 0, 0}));
}

} // namespace
