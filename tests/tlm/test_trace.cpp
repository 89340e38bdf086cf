/// Transaction trace: valid Chrome/Perfetto JSON with one named track per initiator and per
/// memory module, also when the program ends early.

#include "tests/tlm/stream_initiator.h"
#include "tlm/memory.h"
#include "tlm/router.h"
#include "tlm/trace.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <zlib.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace {

std::string out_path(const char* name) {
  return std::string(GRUG_BINARY_DIR) + "/tests/tlm/" + name;
}

nlohmann::json load(const std::string& path) {
  std::ifstream f(path);
  EXPECT_TRUE(f.good()) << path;
  return nlohmann::json::parse(f); // throws (fails the test) on invalid JSON
}

/// "process/thread" names from the metadata events, keyed by (pid, tid).
std::map<std::pair<int, int>, std::string> track_names(const nlohmann::json& doc) {
  std::map<int, std::string> processes;
  std::map<std::pair<int, int>, std::string> threads;
  for (const auto& e : doc["traceEvents"]) {
    if (e["ph"] != "M")
      continue;
    if (e["name"] == "process_name")
      processes[e["pid"].get<int>()] = e["args"]["name"].get<std::string>();
  }
  for (const auto& e : doc["traceEvents"])
    if (e["ph"] == "M" && e["name"] == "thread_name")
      threads[{e["pid"].get<int>(), e["tid"].get<int>()}] =
          processes.at(e["pid"].get<int>()) + "/" + e["args"]["name"].get<std::string>();
  return threads;
}

} // namespace

TEST(Trace, RouterAndMemoryWriteOneTrackPerInitiatorAndModule) {
  const std::string path = out_path("trace_tracks.json");
  {
    vp::Trace trace(path);
    vp::Router bus("bus", vp::Router::Params{});
    vp::Memory::Params mp;
    mp.size = 1 << 20;
    mp.modules = 4;
    vp::Memory mem("mem", mp);
    bus.map("dram", 0x8000'0000, mp.size, mem.in);
    vp_test::StreamInitiator cpu0("cpu0", 10), cpu1("cpu1", 10);
    cpu0.out.bind(bus.initiator_socket("cpu0"));
    cpu1.out.bind(bus.initiator_socket("cpu1"));
    for (uint64_t k = 0; k < 8; ++k) {
      cpu0.requests.push_back({k * 4, 0x8000'0000 + k * 64, 64, false});
      cpu1.requests.push_back({k * 4, 0x8001'0000 + k * 64, 128, true}); // spans 2 modules
    }
    bus.set_trace(&trace);
    mem.set_trace(&trace);
    sc_core::sc_start();
    // metadata (process name, and per track a name and a sort index), bus, module events
    EXPECT_EQ(trace.events(), (1u + 2 * 2) + (1 + 4 * 2) + 16 + 8 + 16);
  } // the trace closes here
  const auto doc = load(path);
  const auto names = track_names(doc);
  std::set<std::string> expected = {"bus/cpu0", "bus/cpu1"};
  for (int m = 0; m < 4; ++m)
    expected.insert("mem/module" + std::to_string(m));
  std::set<std::string> got;
  for (const auto& [key, name] : names)
    got.insert(name);
  EXPECT_EQ(got, expected);

  std::map<std::string, int> events_per_track;
  for (const auto& e : doc["traceEvents"]) {
    if (e["ph"] != "X")
      continue;
    EXPECT_GE(e["dur"].get<double>(), 0.0);
    EXPECT_TRUE(e["args"].contains("addr"));
    events_per_track[names.at({e["pid"].get<int>(), e["tid"].get<int>()})]++;
  }
  EXPECT_EQ(events_per_track["bus/cpu0"], 8);
  EXPECT_EQ(events_per_track["bus/cpu1"], 8);
  int module_events = 0;
  for (int m = 0; m < 4; ++m)
    module_events += events_per_track["mem/module" + std::to_string(m)];
  EXPECT_EQ(module_events, 8 + 16);
}

TEST(Trace, FileIsValidJsonWhenTheProgramExitsEarly) {
  const std::string path = out_path("trace_exit.json");
  EXPECT_EXIT(
      {
        auto* trace = new vp::Trace(path); // never destroyed: closed by the exit handler
        const uint32_t t = trace->track("bus", "cpu0");
        trace->complete(t, "read \"x\"", 1000, 2000, 0x80000000, 4);
        std::exit(0);
      },
      ::testing::ExitedWithCode(0), "");
  const auto doc = load(path);
  ASSERT_EQ(doc["traceEvents"].size(), 4u);
  EXPECT_EQ(doc["traceEvents"][3]["name"], "read \"x\"");
  EXPECT_EQ(doc["traceEvents"][3]["ts"].get<double>(), 0.001);
  EXPECT_EQ(doc["traceEvents"][3]["dur"].get<double>(), 0.002);
}

TEST(Trace, EmptyTraceIsValidAndBadPathIsNamed) {
  const std::string path = out_path("trace_empty.json");
  { vp::Trace trace(path); }
  EXPECT_TRUE(load(path)["traceEvents"].empty());
  try {
    vp::Trace bad("/nonexistent-dir/x.json");
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.json"), std::string::npos);
  }
}

TEST(Trace, FilterKeepsTheWindowTheInitiatorsAndTheAddressRanges) {
  const std::string path = out_path("trace_filter.json");
  vp::InitiatorTag core0("simt.core0"), core10("simt.core10"), pipe("grug.pipeline3"), grug("grug"),
      host("host");
  {
    vp::Trace::Filter f;
    f.start_ps = 10000;
    f.stop_ps = 20000;
    f.initiators = {"simt.core0", "grug"};
    f.ranges = {{0x1000, 0x2000}};
    vp::Trace trace(path, f);
    const uint32_t t = trace.track("bus", "all");
    EXPECT_FALSE(trace.wants(9999, nullptr));
    EXPECT_TRUE(trace.wants(10000, nullptr));
    EXPECT_FALSE(trace.wants(20000, nullptr));
    EXPECT_TRUE(trace.wants(15000, &core0));
    EXPECT_FALSE(trace.wants(15000, &core10)); // a prefix is a whole dotted part
    EXPECT_TRUE(trace.wants(15000, &pipe));
    EXPECT_TRUE(trace.wants(15000, &grug));
    EXPECT_FALSE(trace.wants(15000, &host));
    EXPECT_TRUE(trace.wants_address(0x0ff0, 0x20)); // overlaps the range
    EXPECT_FALSE(trace.wants_address(0x2000, 4));
    trace.complete(t, "kept", 12000, 1000, 0x1800, 64, &core0);
    trace.complete(t, "early", 5000, 1000, 0x1800, 64, &core0);
    trace.complete(t, "late", 20000, 1000, 0x1800, 64, &core0);
    trace.complete(t, "other initiator", 12000, 1000, 0x1800, 64, &host);
    trace.complete(t, "other address", 12000, 1000, 0x3000, 64, &core0);
    trace.slice(t, "slice kept", 13000, 1000, &pipe, "\"n\":1");
    trace.slice(t, "slice late", 25000, 1000, &pipe, "");
  }
  std::vector<std::string> names;
  const auto doc = load(path);
  for (const auto& e : doc["traceEvents"])
    if (e["ph"] == "X")
      names.push_back(e["name"].get<std::string>());
  EXPECT_EQ(names, (std::vector<std::string>{"kept", "slice kept"}));
}

TEST(Trace, GzipFileIsACompleteGzipStreamOfValidJson) {
  const std::string path = out_path("trace_gzip.json.gz");
  {
    vp::Trace trace(path);
    EXPECT_TRUE(trace.compressed());
    const uint32_t t = trace.track("memory", "module0");
    for (uint64_t i = 0; i < 50000; ++i) // more than one buffer of events
      trace.complete(t, "read", i * 1000, 1000, 0x80000000 + 64 * i, 64);
  }
  gzFile gz = gzopen(path.c_str(), "rb");
  ASSERT_NE(gz, nullptr);
  std::string text;
  char buf[65536];
  for (int n; (n = gzread(gz, buf, sizeof buf)) > 0;)
    text.append(buf, static_cast<size_t>(n));
  int err = Z_OK;
  gzerror(gz, &err);
  EXPECT_EQ(err, Z_OK);
  gzclose(gz);
  const auto doc = nlohmann::json::parse(text);
  EXPECT_EQ(doc["traceEvents"].size(), 3u + 50000u);
  EXPECT_EQ(doc["traceEvents"].back()["args"]["addr"], "0x8030d3c0"); // 0x80000000 + 64 * 49999
}
