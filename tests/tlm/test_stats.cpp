#include "tlm/stats.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <unistd.h>

using nlohmann::json;
using ::testing::HasSubstr;

namespace {

/// The message of the StatError that `f` throws ("" if it throws none).
template <typename F>
std::string stat_error(F&& f) {
  try {
    f();
  } catch (const vp::StatError& e) {
    return e.what();
  }
  return "";
}

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "grug_stats_" + std::to_string(::getpid()) + "_" + name;
}

} // namespace

TEST(Stats, CounterCountsAndResets) {
  vp::StatGroup g("bus");
  vp::Counter& c = g.counter("requests", "request", "Requests accepted");
  EXPECT_EQ(c.value(), 0u);
  c.add();
  c.add(10);
  c += 5;
  ++c;
  EXPECT_EQ(c.value(), 17u);
  EXPECT_EQ(c.name(), "requests");
  EXPECT_EQ(c.path(), "bus.requests");
  EXPECT_EQ(c.unit(), "request");
  EXPECT_EQ(c.desc(), "Requests accepted");
  g.reset();
  EXPECT_EQ(c.value(), 0u);
}

TEST(Stats, JsonDumpIsFlatByFullPath) {
  vp::StatGroup memory("memory");
  vp::StatGroup module0(memory, "module0");
  module0.counter("bytes_read", "byte", "Bytes read from this module").add(123);
  memory.scalar("utilisation", "ratio", "Busy fraction").set(0.25);

  const json expected = {
      {"memory.module0.bytes_read",
       {{"type", "counter"},
        {"value", 123},
        {"unit", "byte"},
        {"desc", "Bytes read from this module"}}},
      {"memory.utilisation",
       {{"type", "scalar"}, {"value", 0.25}, {"unit", "ratio"}, {"desc", "Busy fraction"}}},
  };
  EXPECT_EQ(memory.to_json(), expected);
  // A child dumps only itself, still by full path.
  EXPECT_EQ(module0.to_json().size(), 1u);
  EXPECT_TRUE(module0.to_json().contains("memory.module0.bytes_read"));
  EXPECT_EQ(module0.path(), "memory.module0");
}

TEST(Stats, RootWithEmptyNameAddsNoPrefix) {
  vp::StatGroup root("");
  vp::StatGroup bus(root, "bus");
  bus.counter("requests", "request", "Requests");
  root.counter("cycles", "cycle", "Simulated cycles");
  const json j = root.to_json();
  EXPECT_TRUE(j.contains("bus.requests"));
  EXPECT_TRUE(j.contains("cycles"));
  EXPECT_EQ(bus.path(), "bus");
}

TEST(Stats, ScalarNonFiniteDumpsAsNull) {
  vp::StatGroup g("g");
  vp::Scalar& s = g.scalar("ipc", "insn/cycle", "Instructions per cycle");
  s.set(1.5);
  EXPECT_DOUBLE_EQ(s.value(), 1.5);
  s.set(std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(g.to_json()["g.ipc"]["value"].is_null());
  s.set(std::numeric_limits<double>::infinity());
  EXPECT_TRUE(g.to_json()["g.ipc"]["value"].is_null());
  g.reset();
  EXPECT_EQ(s.value(), 0.0);
}

TEST(Stats, HistogramBucketsUnderflowOverflow) {
  vp::StatGroup g("bus");
  vp::Histogram& h = g.histogram("queue_delay", "cycle", "Queueing delay", 10.0, 4);
  h.sample(0);     // bucket 0 lower edge
  h.sample(9.5);   // bucket 0
  h.sample(10);    // bucket 1 lower edge
  h.sample(39.9);  // bucket 3
  h.sample(40);    // last edge: overflow
  h.sample(1e300); // overflow
  h.sample(-0.5);  // underflow
  h.sample(25, 3); // bucket 2, weight 3
  EXPECT_EQ(h.buckets(), (std::vector<uint64_t>{2, 1, 3, 1}));
  EXPECT_EQ(h.underflow(), 1u);
  EXPECT_EQ(h.overflow(), 2u);
  EXPECT_EQ(h.count(), 10u);
  EXPECT_DOUBLE_EQ(h.sum(), 0 + 9.5 + 10 + 39.9 + 40 + 1e300 - 0.5 + 75);
  EXPECT_DOUBLE_EQ(h.min(), -0.5);
  EXPECT_DOUBLE_EQ(h.max(), 1e300);

  const json j = g.to_json()["bus.queue_delay"];
  EXPECT_EQ(j["type"], "histogram");
  EXPECT_EQ(j["unit"], "cycle");
  EXPECT_EQ(j["desc"], "Queueing delay");
  EXPECT_EQ(j["count"], 10);
  EXPECT_EQ(j["buckets"], json({2, 1, 3, 1}));
  EXPECT_EQ(j["underflow"], 1);
  EXPECT_EQ(j["overflow"], 2);
  EXPECT_EQ(j["scale"], "linear");
  EXPECT_EQ(j["lower"], 0.0);
  EXPECT_EQ(j["bucket_width"], 10.0);
  EXPECT_EQ(j["min"], -0.5);
  EXPECT_EQ(j["max"], 1e300);
  EXPECT_EQ(j["nan"], 0);
  EXPECT_FALSE(j.contains("value"));
}

TEST(Stats, HistogramMeanMinMax) {
  vp::StatGroup g("g");
  vp::Histogram& h = g.histogram("latency", "cycle", "Latency", 1.0, 8);
  for (int v : {3, 5, 7, 1})
    h.sample(v);
  EXPECT_EQ(h.count(), 4u);
  EXPECT_DOUBLE_EQ(h.sum(), 16.0);
  EXPECT_DOUBLE_EQ(h.mean(), 4.0);
  EXPECT_DOUBLE_EQ(h.min(), 1.0);
  EXPECT_DOUBLE_EQ(h.max(), 7.0);
  EXPECT_EQ(g.to_json()["g.latency"]["mean"], 4.0);
  h.sample(2, 0); // zero weight: no effect
  EXPECT_EQ(h.count(), 4u);
  EXPECT_DOUBLE_EQ(h.min(), 1.0);
}

TEST(Stats, HistogramWithLowerBound) {
  vp::StatGroup g("g");
  vp::Histogram& h = g.histogram("temp", "K", "Temperature", 0.5, 4, -1.0);
  h.sample(-1.0);  // bucket 0
  h.sample(-0.75); // bucket 0
  h.sample(0.0);   // bucket 2
  h.sample(0.99);  // bucket 3
  h.sample(1.0);   // overflow
  h.sample(-1.01); // underflow
  EXPECT_EQ(h.buckets(), (std::vector<uint64_t>{2, 0, 1, 1}));
  EXPECT_EQ(h.underflow(), 1u);
  EXPECT_EQ(h.overflow(), 1u);
  EXPECT_EQ(g.to_json()["g.temp"]["lower"], -1.0);
}

TEST(Stats, HistogramEmptyAndNan) {
  vp::StatGroup g("g");
  vp::Histogram& h = g.histogram("h", "cycle", "H", 1.0, 2);
  json j = g.to_json()["g.h"];
  EXPECT_EQ(j["count"], 0);
  EXPECT_TRUE(j["min"].is_null());
  EXPECT_TRUE(j["max"].is_null());
  EXPECT_TRUE(j["mean"].is_null());
  EXPECT_EQ(h.mean(), 0.0);
  h.sample(std::nan(""), 2);
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.nan_count(), 2u);
  EXPECT_EQ(g.to_json()["g.h"]["nan"], 2);
  h.sample(1.5);
  h.reset();
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.nan_count(), 0u);
  EXPECT_EQ(h.buckets(), (std::vector<uint64_t>{0, 0}));
  EXPECT_EQ(h.sum(), 0.0);
  // After a reset the next sample sets min and max afresh.
  h.sample(1.25);
  EXPECT_EQ(h.min(), 1.25);
  EXPECT_EQ(h.max(), 1.25);
}

TEST(Stats, Log2HistogramBuckets) {
  vp::StatGroup g("grug");
  vp::Histogram& h = g.log2_histogram("latency", "cycle", "Latency", 5); // up to 2^4
  h.sample(0);                                                           // [0, 1)
  h.sample(0.75);                                                        // [0, 1)
  h.sample(1);                                                           // [1, 2)
  h.sample(3.5);                                                         // [2, 4)
  h.sample(4);                                                           // [4, 8)
  h.sample(15.9);                                                        // [8, 16)
  h.sample(16);                                                          // overflow
  h.sample(-1);                                                          // underflow
  h.sample(1e308);                                                       // overflow
  h.sample(std::numeric_limits<double>::infinity());                     // overflow
  h.sample(6, 2);                                                        // [4, 8), weight 2
  EXPECT_TRUE(h.log2());
  EXPECT_EQ(h.buckets(), (std::vector<uint64_t>{2, 1, 1, 3, 1}));
  EXPECT_EQ(h.underflow(), 1u);
  EXPECT_EQ(h.overflow(), 3u);
  EXPECT_EQ(h.count(), 12u);
  const json j = g.to_json()["grug.latency"];
  EXPECT_EQ(j["scale"], "log2");
  EXPECT_EQ(j["lower"], 0.0);
  EXPECT_FALSE(j.contains("bucket_width"));
  EXPECT_EQ(j["buckets"], json({2, 1, 1, 3, 1}));
}

TEST(Stats, Log2HistogramIntegerSamplesMatchDoubleSamples) {
  vp::StatGroup g("");
  vp::Histogram& a = g.log2_histogram("a", "cycle", "A", 64);
  vp::Histogram& b = g.log2_histogram("b", "cycle", "B", 64);
  std::vector<uint64_t> values{0,
                               1,
                               2,
                               3,
                               4,
                               7,
                               8,
                               1000,
                               1023,
                               1024,
                               uint64_t{1} << 40,
                               (uint64_t{1} << 52) - 1,
                               uint64_t{1} << 52,
                               (uint64_t{1} << 53) + 2,
                               uint64_t{1} << 62,
                               (uint64_t{1} << 63) - 1,
                               ~uint64_t{0}};
  for (uint64_t k = 0; k < 64; ++k) {
    values.push_back(uint64_t{1} << k);
    values.push_back((uint64_t{1} << k) - 1);
    values.push_back((uint64_t{1} << k) + 1);
  }
  for (const uint64_t v : values) {
    a.sample_integer(v);
    // (A double rounds 2^63 - 1 up to 2^63, the next bucket: the integer path does not.)
    if (v < uint64_t{1} << 53)
      b.sample(static_cast<double>(v));
  }
  vp::Histogram& e = g.log2_histogram("e", "cycle", "E", 64);
  for (const uint64_t v : values)
    if (v < uint64_t{1} << 53)
      e.sample_integer(v);
  EXPECT_EQ(e.buckets(), b.buckets());
  EXPECT_EQ(e.overflow(), b.overflow());
  EXPECT_EQ(e.count(), b.count());
  // Above 2^53 the integer path still finds the highest set bit: 2^63 - 1 is in bucket 63.
  EXPECT_EQ(a.buckets()[63], 5u); // 2^62 (twice), 2^62 + 1, 2^63 - 1 (twice)
  EXPECT_EQ(a.overflow(), 3u);    // 2^63, 2^63 + 1, 2^64 - 1
  // Each power of two opens its bucket: 2^k lands in bucket k + 1.
  vp::Histogram& c = g.log2_histogram("c", "cycle", "C", 64);
  c.sample_integer(uint64_t{1} << 20);
  EXPECT_EQ(c.buckets()[21], 1u);
  c.sample_integer((uint64_t{1} << 20) - 1);
  EXPECT_EQ(c.buckets()[20], 1u);
}

TEST(Stats, HistogramBadShapeNamesTheStat) {
  vp::StatGroup g("bus");
  EXPECT_THAT(stat_error([&] { g.histogram("h", "cycle", "H", 0.0, 4); }),
              HasSubstr("histogram 'bus.h': bucket width must be positive"));
  EXPECT_THAT(stat_error([&] { g.histogram("h", "cycle", "H", -1.0, 4); }), HasSubstr("'bus.h'"));
  EXPECT_THAT(stat_error([&] { g.histogram("h", "cycle", "H", std::nan(""), 4); }),
              HasSubstr("'bus.h'"));
  EXPECT_THAT(stat_error([&] { g.histogram("h", "cycle", "H", 1.0, 0); }),
              HasSubstr("histogram 'bus.h': needs at least one bucket"));
  EXPECT_THAT(stat_error([&] { g.log2_histogram("h", "cycle", "H", 0); }),
              HasSubstr("histogram 'bus.h': a log2 histogram needs 1 to 1025 buckets, got 0"));
  EXPECT_THAT(stat_error([&] { g.log2_histogram("h", "cycle", "H", 1026); }),
              HasSubstr("got 1026"));
  EXPECT_THAT(stat_error([&] {
                g.histogram("h", "cycle", "H", 1.0, 2, std::numeric_limits<double>::infinity());
              }),
              HasSubstr("lower bound must be finite"));
  // The failed declarations left no stat behind, so the name is still free.
  EXPECT_NO_THROW(g.histogram("h", "cycle", "H", 1.0, 4));
}

TEST(Stats, FormulaIsEvaluatedAtDumpTime) {
  vp::StatGroup g("memory");
  vp::Counter& bytes = g.counter("bytes", "byte", "Bytes moved");
  vp::Counter& cycles = g.counter("cycles", "cycle", "Cycles elapsed");
  g.formula("bandwidth", "byte/cycle", "Delivered bandwidth", [&] {
    return static_cast<double>(bytes.value()) / static_cast<double>(cycles.value());
  });
  // 0/0 is NaN: dumped as null, not as an invalid JSON number.
  EXPECT_TRUE(g.to_json()["memory.bandwidth"]["value"].is_null());
  bytes.add(640);
  cycles.add(10);
  json j = g.to_json()["memory.bandwidth"];
  EXPECT_EQ(j["type"], "formula");
  EXPECT_EQ(j["value"], 64.0);
  EXPECT_EQ(j["unit"], "byte/cycle");
  cycles.add(10);
  EXPECT_EQ(g.to_json()["memory.bandwidth"]["value"], 32.0);
  const auto* f = dynamic_cast<const vp::Formula*>(g.find("bandwidth"));
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->value(), 32.0);
  // reset() zeroes the inputs; the formula follows.
  g.reset();
  bytes.add(5);
  cycles.add(1);
  EXPECT_EQ(f->value(), 5.0);
}

TEST(Stats, FormulaErrorNamesTheFormula) {
  vp::StatGroup g("grug");
  g.formula("broken", "1", "Always fails", []() -> double { throw std::runtime_error("boom"); });
  EXPECT_THAT(stat_error([&] { (void)g.to_json(); }),
              HasSubstr("formula 'grug.broken' failed: boom"));
  EXPECT_THAT(stat_error([&] { g.formula("empty", "1", "No function", nullptr); }),
              HasSubstr("formula 'grug.empty': no function given"));
}

TEST(Stats, DuplicateNameIsAnErrorNamingTheStat) {
  vp::StatGroup bus("bus");
  vp::StatGroup cpu0(bus, "cpu0");
  cpu0.counter("requests", "request", "Requests");
  EXPECT_THAT(stat_error([&] { cpu0.counter("requests", "request", "Again"); }),
              HasSubstr("duplicate stat 'bus.cpu0.requests'"));
  EXPECT_THAT(stat_error([&] { cpu0.histogram("requests", "request", "Again", 1.0, 2); }),
              HasSubstr("duplicate stat 'bus.cpu0.requests'"));
  EXPECT_THAT(stat_error([&] { cpu0.formula("requests", "1", "Again", [] { return 0.0; }); }),
              HasSubstr("duplicate stat 'bus.cpu0.requests'"));
  // Stats and child groups share one namespace per group.
  EXPECT_THAT(stat_error([&] { vp::StatGroup again(bus, "cpu0"); }),
              HasSubstr("duplicate group 'bus.cpu0'"));
  EXPECT_THAT(stat_error([&] { bus.counter("cpu0", "1", "Clashes with the group"); }),
              HasSubstr("duplicate stat 'bus.cpu0': group 'bus' already has a group named 'cpu0'"));
  // The same name in different groups is fine.
  EXPECT_NO_THROW(bus.counter("requests", "request", "All requests"));
}

TEST(Stats, MalformedNamesAreErrors) {
  vp::StatGroup g("g");
  EXPECT_THAT(stat_error([&] { g.counter("", "1", "x"); }),
              HasSubstr("name in group 'g' is empty"));
  EXPECT_THAT(stat_error([&] { g.counter("a.b", "1", "x"); }),
              HasSubstr("'g.a.b' may not contain"));
  EXPECT_THAT(stat_error([&] { g.counter("a b", "1", "x"); }),
              HasSubstr("'g.a b' may not contain"));
  EXPECT_THAT(stat_error([&] { vp::StatGroup bad("x.y"); }),
              HasSubstr("group name 'x.y' may not contain"));
  EXPECT_THAT(stat_error([&] { vp::StatGroup child(g, ""); }), HasSubstr("empty"));
}

TEST(Stats, ResetIsRecursiveAndKeepsFormulas) {
  vp::StatGroup root("root");
  vp::StatGroup child(root, "child");
  vp::StatGroup& grandchild = child.child("grandchild");
  vp::Counter& a = root.counter("a", "1", "A");
  vp::Counter& b = child.counter("b", "1", "B");
  vp::Histogram& h = grandchild.histogram("h", "1", "H", 1.0, 2);
  vp::Scalar& s = grandchild.scalar("s", "1", "S");
  root.formula("f", "1", "F", [] { return 7.0; });
  a.add(1);
  b.add(2);
  h.sample(1);
  s.set(3);
  child.reset(); // only the subtree
  EXPECT_EQ(a.value(), 1u);
  EXPECT_EQ(b.value(), 0u);
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(s.value(), 0.0);
  root.reset();
  EXPECT_EQ(a.value(), 0u);
  EXPECT_EQ(root.to_json()["root.f"]["value"], 7.0);
  EXPECT_TRUE(root.to_json().contains("root.child.grandchild.h"));
}

TEST(Stats, StatAddressesAreStable) {
  vp::StatGroup g("g");
  vp::Counter& first = g.counter("c0", "1", "First");
  std::vector<vp::Counter*> all{&first};
  all.reserve(1000);
  for (int i = 1; i < 1000; ++i)
    all.push_back(&g.counter("c" + std::to_string(i), "1", "More"));
  first.add(42);
  EXPECT_EQ(g.find("c0"), &first);
  EXPECT_EQ(g.find("c999"), all.back());
  EXPECT_EQ(g.to_json()["g.c0"]["value"], 42);
  std::vector<vp::StatGroup*> children;
  children.reserve(100);
  for (int i = 0; i < 100; ++i)
    children.push_back(&g.child("m" + std::to_string(i)));
  children.front()->counter("x", "1", "X").add(1);
  EXPECT_EQ(g.to_json()["g.m0.x"]["value"], 1);
}

TEST(Stats, FindAndForEachInPathOrder) {
  vp::StatGroup g("top");
  vp::StatGroup& b = g.child("b");
  vp::StatGroup& a = g.child("a");
  b.counter("z", "1", "Z");
  a.counter("y", "1", "Y");
  g.counter("x", "1", "X");
  std::vector<std::string> paths;
  g.for_each([&](const std::string& path, const vp::Stat&) { paths.push_back(path); });
  EXPECT_EQ(paths, (std::vector<std::string>{"top.a.y", "top.b.z", "top.x"}));
  EXPECT_NE(g.find("a.y"), nullptr);
  EXPECT_EQ(g.find("a.y")->path(), "top.a.y");
  EXPECT_EQ(g.find("a"), nullptr); // a group, not a stat
  EXPECT_EQ(g.find("a.z"), nullptr);
  EXPECT_EQ(g.find("x.y"), nullptr); // a stat has no children
  EXPECT_EQ(g.find("nope"), nullptr);
}

TEST(Stats, SummaryIsAlignedInPathOrder) {
  vp::StatGroup g("mem");
  g.counter("reads", "access", "Reads").add(1234);
  g.scalar("util", "ratio", "Utilisation").set(0.5);
  vp::Histogram& h = g.histogram("lat", "cycle", "Latency", 1.0, 4);
  h.sample(2);
  h.sample(4);
  g.formula("ratio", "", "Unitless", [] { return 2.0; });
  EXPECT_EQ(g.summary(), "mem.lat    n=2 mean=3 min=2 max=4 over=1  cycle\n"
                         "mem.ratio                              2\n"
                         "mem.reads                           1234  access\n"
                         "mem.util                             0.5  ratio\n");
}

TEST(Stats, ChildGroupLifetimes) {
  auto root = std::make_unique<vp::StatGroup>("root");
  {
    vp::StatGroup temporary(*root, "temporary");
    temporary.counter("c", "1", "C");
    EXPECT_TRUE(root->to_json().contains("root.temporary.c"));
  }
  // A destroyed child leaves the parent's dump, and its name is free again.
  EXPECT_TRUE(root->to_json().empty());
  vp::StatGroup again(*root, "temporary");
  again.counter("d", "1", "D").add(3);
  EXPECT_EQ(root->to_json()["root.temporary.d"]["value"], 3);
  // A child that outlives its parent keeps working on its own.
  root.reset();
  EXPECT_EQ(again.to_json()["root.temporary.d"]["value"], 3);
}

TEST(Stats, WriteJsonFile) {
  vp::StatGroup g("sim");
  g.counter("cycles", "cycle", "Cycles").add(99);
  const std::string path = temp_path("write.json");
  g.write_json(path);
  std::ifstream in(path);
  ASSERT_TRUE(in.good());
  const json back = json::parse(in);
  EXPECT_EQ(back, g.to_json());
  std::remove(path.c_str());
  EXPECT_THAT(stat_error([&] { g.write_json("/nonexistent-dir/stats.json"); }),
              HasSubstr("cannot write stats file '/nonexistent-dir/stats.json'"));
}

TEST(Stats, StandaloneHistogramValidatesShape) {
  EXPECT_THROW(vp::Histogram("h", "1", "H", 0.0, 1), vp::StatError);
  vp::Histogram h("h", "1", "H", 2.0, 3);
  h.sample(5);
  EXPECT_EQ(h.buckets(), (std::vector<uint64_t>{0, 0, 1}));
  EXPECT_EQ(h.path(), "h");
}

TEST(Stats, SeriesKeepsPointsInOrder) {
  vp::StatGroup g("run");
  vp::Series& s = g.series("rays_done", "ray", "Rays completed", "cycle");
  EXPECT_EQ(s.value_text(), "0 points");
  s.add(100, 1);
  s.add(250, 2);
  s.add(std::numeric_limits<double>::infinity(), 3);
  const json j = g.to_json()["run.rays_done"];
  EXPECT_EQ(j["type"], "series");
  EXPECT_EQ(j["unit"], "ray");
  EXPECT_EQ(j["x_unit"], "cycle");
  EXPECT_EQ(j["count"], 3);
  EXPECT_EQ(j["points"][0], json::array({100.0, 1.0}));
  EXPECT_EQ(j["points"][1], json::array({250.0, 2.0}));
  EXPECT_TRUE(j["points"][2][0].is_null());
  g.reset();
  EXPECT_TRUE(s.points().empty());
}

TEST(Stats, BreakdownSumsPartsByName) {
  vp::StatGroup g("memory");
  vp::Breakdown& b = g.breakdown("bytes_by_region", "byte", "Bytes read per region");
  b.add("triangles", 48);
  b.add("kd_nodes", 8);
  b.add("triangles", 96);
  EXPECT_EQ(b.total(), 152u);
  EXPECT_EQ(b.value_text(), "152 kd_nodes=8 triangles=144");
  const json j = g.to_json()["memory.bytes_by_region"];
  EXPECT_EQ(j["type"], "breakdown");
  EXPECT_EQ(j["value"], json({{"kd_nodes", 8}, {"triangles", 144}}));
  EXPECT_EQ(j["total"], 152);
  EXPECT_THROW(g.breakdown("bytes_by_region", "byte", "again"), vp::StatError);
  g.reset();
  EXPECT_EQ(b.total(), 0u);
}

TEST(Stats, TextHoldsAStringValue) {
  vp::StatGroup root("");
  vp::StatGroup& g = root.child("provenance");
  vp::Text& t = g.text("commit", "", "git commit of the build");
  t.set("0123456789ab-dirty");
  EXPECT_EQ(t.value_text(), "0123456789ab-dirty");
  EXPECT_EQ(root.to_json()["provenance.commit"], json({{"type", "text"},
                                                       {"value", "0123456789ab-dirty"},
                                                       {"unit", ""},
                                                       {"desc", "git commit of the build"}}));
  EXPECT_THROW(g.text("commit", "", "again"), vp::StatError);
  root.reset();
  EXPECT_EQ(t.value(), "");
}

// An auto-width histogram keeps the whole distribution: its buckets are those of a fixed
// histogram of the final width, with nothing in overflow, for integer and double samples alike.
TEST(Stats, AutoWidthHistogramKeepsTheDistributionAtEveryScale) {
  vp::StatGroup g("mem");
  vp::Histogram& a = g.auto_histogram("a", "cycle", "A", 64);
  vp::Histogram& b = g.auto_histogram("b", "cycle", "B", 64);
  vp::Histogram& fixed = g.histogram("fixed", "cycle", "Fixed", 16, 64);
  EXPECT_EQ(a.bucket_width(), 1.0);
  std::mt19937_64 rng(7);
  for (int i = 0; i < 5000; ++i) {
    const uint64_t v = rng() % 1000;
    a.sample_integer(v);
    b.sample(static_cast<double>(v));
    fixed.sample_integer(v);
  }
  a.sample_integer(999); // the largest sample fixes the width: 999 / 64 -> 16
  b.sample(999.0);
  fixed.sample_integer(999);
  EXPECT_EQ(a.bucket_width(), 16.0);
  EXPECT_EQ(a.buckets(), fixed.buckets());
  EXPECT_EQ(b.buckets(), fixed.buckets());
  EXPECT_EQ(a.overflow(), 0u);
  EXPECT_EQ(a.count(), 5001u);
  EXPECT_EQ(a.to_json()["auto_width"], true);
  EXPECT_EQ(a.to_json()["bucket_width"], 16.0);

  a.sample_integer(uint64_t{1} << 40); // far beyond: the width doubles until it fits
  EXPECT_EQ(a.bucket_width(), static_cast<double>(uint64_t{1} << 35));
  EXPECT_EQ(a.overflow(), 0u);
  EXPECT_EQ(a.buckets()[0], 5001u);
  EXPECT_EQ(a.buckets()[32], 1u);

  a.reset(); // the same samples after a reset give the same buckets
  EXPECT_EQ(a.bucket_width(), 1.0);
  a.sample_integer(5);
  EXPECT_EQ(a.buckets()[5], 1u);
}

TEST(Stats, AutoWidthHistogramNeedsAnEvenBucketCount) {
  vp::StatGroup g("bus");
  EXPECT_THAT(stat_error([&] { g.auto_histogram("h", "cycle", "H", 3); }),
              HasSubstr("histogram 'bus.h': an auto-width histogram needs an even number"));
  EXPECT_THAT(stat_error([&] { g.auto_histogram("h", "cycle", "H", 0); }), HasSubstr("got 0"));
}

// group(path) finds the groups that exist and makes the rest, so that per-initiator stats can
// nest under a socket's group ("bus.simt" then "bus.simt.core3").
TEST(Stats, GroupPathFindsOrMakesNestedGroups) {
  vp::StatGroup root("bus");
  vp::StatGroup& simt = root.child("simt");
  simt.counter("requests", "transactions", "R");
  vp::StatGroup& core = root.group("simt.core3");
  EXPECT_EQ(&root.group("simt"), &simt);
  EXPECT_EQ(&root.group("simt.core3"), &core);
  EXPECT_EQ(core.path(), "bus.simt.core3");
  core.counter("requests", "transactions", "R");
  EXPECT_TRUE(root.to_json().contains("bus.simt.core3.requests"));
  EXPECT_THAT(stat_error([&] { root.group("simt.requests.x"); }),
              HasSubstr("group 'bus.simt.requests': 'requests' is a stat, not a group"));
  EXPECT_THAT(stat_error([&] { root.group("simt..x"); }), HasSubstr("empty"));
}
