// `grugsim run` end to end: the frame firmware (host program + kernels) on the platform, its
// per-ray results against the native reference tracer (bit for bit) and Embree, the
// statistics keys scripts rely on, determinism, and a fault that still writes the results.
#include "models/frame/frame_run.h"
#include "models/platform/platform.h"
#include "tlm/config.h"
#include "tlm/stats.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct CliRun {
  int status = -1;
  fs::path out;
  json stats, reference, agreement;
  std::string log;
};

/// Runs grugsim run with `args` into a fresh folder named `name`; parses its outputs.
CliRun grugsim_run(const std::string& name, const std::string& args) {
  CliRun r;
  r.out = fs::path(GRUG_BINARY_DIR) / "tests" / "frame" / ("out_" + name);
  fs::remove_all(r.out);
  fs::create_directories(r.out);
  const fs::path log = r.out / "log.txt";
  const std::string cmd = fmt::format("'{}/grugsim' run {} --out '{}' > '{}' 2>&1", GRUG_BINARY_DIR,
                                      args, r.out.string(), log.string());
  const int raw = std::system(cmd.c_str());
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream lf(log);
  r.log.assign(std::istreambuf_iterator<char>(lf), {});
  const auto load = [&](const char* file, json& j) {
    std::ifstream f(r.out / file);
    if (f)
      j = json::parse(f);
  };
  load("stats.json", r.stats);
  load("reference.json", r.reference);
  load("agreement.json", r.agreement);
  return r;
}

std::string scene(const char* file) {
  return fmt::format("--scene '{}/scenes/{}'", GRUG_SOURCE_DIR, file);
}

double value(const CliRun& r, const std::string& key) {
  return r.stats.at(key).at("value").get<double>();
}

uint64_t part(const CliRun& r, const std::string& key, const std::string& name) {
  return r.stats.at(key).at("value").value(name, uint64_t{0});
}

void expect_exact_frame(const CliRun& r) {
  ASSERT_EQ(r.status, 0) << r.log;
  EXPECT_EQ(r.reference.at("match_fraction").get<double>(), 1.0) << r.reference.dump(2);
  EXPECT_EQ(value(r, "reference.match_fraction"), 1.0);
  EXPECT_GE(value(r, "embree.agree_fraction"), 0.9999);
  EXPECT_TRUE(fs::file_size(r.out / "image.png") > 0);
  EXPECT_GT(value(r, "sim.cycles"), 0);
}

TEST(Frame, EveryKernelMatchesTheReferenceOnTheCornellBox) {
  for (const char* kernel : {"kdtree", "grug", "bvh", "grug_bvh"}) {
    SCOPED_TRACE(kernel);
    const CliRun r = grugsim_run(fmt::format("cornell_{}", kernel),
                                 fmt::format("{} --kernel {} --grid 128 --width 48 --height 40",
                                             scene("cornell_box.glb"), kernel));
    expect_exact_frame(r);
    EXPECT_EQ(value(r, "rays.total"), 48 * 40);
    // Bytes read per region: the scene's triangles are read, the outputs only written.
    EXPECT_GT(part(r, "memory.bytes_by_region", "triangles"), 0u);
    EXPECT_EQ(part(r, "memory.bytes_by_region", "framebuffer"), 0u);
  }
}

TEST(Frame, StatisticsHaveTheDocumentedKeys) {
  const CliRun r =
      grugsim_run("keys", scene("utah_teapot.glb") + " --grid 256 --width 32 --height 32");
  expect_exact_frame(r);
  for (const char* key :
       {"sim.cycles", "sim.host_seconds", "simt.lane_instructions", "simt.warp_instructions",
        "simt.efficiency", "traversal.down_steps", "grug.requests", "grug.cache.hits",
        "grug.cache.misses", "memory.bytes_by_region", "memory.bytes_by_module",
        "embree.agree_fraction", "reference.match_fraction", "firmware.lane_instructions",
        "firmware.warp_instructions", "rays.completed"})
    EXPECT_TRUE(r.stats.contains(key)) << key;
  // The instruction groups add up to the cluster's count.
  EXPECT_EQ(r.stats.at("firmware.lane_instructions").at("total").get<double>(),
            value(r, "simt.lane_instructions"));
  EXPECT_GT(part(r, "firmware.lane_instructions", "grug_software"), 0u);
  EXPECT_GT(value(r, "grug.requests"), 0);
  // The completion series ends with every ray done.
  const json& points = r.stats.at("rays.completed").at("points");
  ASSERT_FALSE(points.empty());
  EXPECT_EQ(points.back()[1].get<double>(), 32 * 32);
}

TEST(Frame, GrugDoesLessTraversalThanTheKdTreeOnTheBunny) {
  const std::string common = scene("stanford_bunny.glb") + " --width 48 --height 48 --grid 512";
  const CliRun kd = grugsim_run("bunny_kd", common + " --kernel kdtree");
  const CliRun gr = grugsim_run("bunny_grug", common + " --kernel grug");
  expect_exact_frame(kd);
  expect_exact_frame(gr);
  EXPECT_LT(part(gr, "firmware.lane_instructions", "traversal"),
            part(kd, "firmware.lane_instructions", "traversal"));
  EXPECT_LT(value(gr, "traversal.down_steps"), value(kd, "traversal.down_steps"));
  EXPECT_EQ(value(kd, "grug.requests"), 0);
}

TEST(Frame, TimedModeGivesTheSameRaysInMoreCycles) {
  const std::string common = scene("cornell_box.glb") + " --grid 128 --width 32 --height 32";
  const CliRun f = grugsim_run("cornell_functional", common);
  const CliRun t = grugsim_run("cornell_timed", common + " --mode timed");
  expect_exact_frame(f);
  expect_exact_frame(t);
  EXPECT_EQ(value(f, "simt.lane_instructions"), value(t, "simt.lane_instructions"));
  EXPECT_GT(value(t, "sim.cycles"), value(f, "sim.cycles"));
}

TEST(Frame, TwoRunsGiveIdenticalStatisticsApartFromHostTime) {
  const std::string args = scene("utah_teapot.glb") +
                           " --grid 128 --width 24 --height 24 --mode timed --set run.shadows=true "
                           "--set run.ao_rays=2";
  CliRun a = grugsim_run("determinism_a", args);
  CliRun b = grugsim_run("determinism_b", args);
  ASSERT_EQ(a.status, 0) << a.log;
  ASSERT_EQ(b.status, 0) << b.log;
  for (CliRun* r : {&a, &b})
    for (auto it = r->stats.begin(); it != r->stats.end();)
      it = it.value().value("unit", "") == "s" || it.key().find("per_second") != std::string::npos
               ? r->stats.erase(it)
               : std::next(it);
  EXPECT_EQ(a.stats, b.stats);
}

// Secondary rays (run.shadows, run.ao_rays) in a second launch: every kernel in both modes on the
// Cornell box (an interior: walls occlude), every secondary ray matching the native reference
// bit for bit and Embree; the primary pass's figures stay the primary launch's; every structure
// occludes the same rays.
TEST(Frame, SecondaryRaysMatchTheReferenceAndEmbree) {
  const std::string common = scene("cornell_box.glb") +
                             " --grid 128 --width 32 --height 32 --set run.shadows=true "
                             "--set run.ao_rays=4 --set run.ao_distance=0.5";
  double occluded[2] = {0, 0};
  for (const char* mode : {"functional", "timed"})
    for (const char* kernel : {"kdtree", "grug", "bvh", "grug_bvh"}) {
      SCOPED_TRACE(fmt::format("{} {}", mode, kernel));
      const CliRun plain =
          grugsim_run(fmt::format("secondary_off_{}_{}", mode, kernel),
                      fmt::format("{} --grid 128 --width 32 --height 32 --mode {} --kernel {}",
                                  scene("cornell_box.glb"), mode, kernel));
      expect_exact_frame(plain);
      const CliRun r = grugsim_run(fmt::format("secondary_{}_{}", mode, kernel),
                                   fmt::format("{} --mode {} --kernel {}", common, mode, kernel));
      expect_exact_frame(r);
      const double hits = value(r, "rays.hit");
      ASSERT_GT(hits, 0);
      EXPECT_EQ(value(r, "secondary.shadow.rays") + value(r, "secondary.shadow.not_traced"), hits);
      EXPECT_EQ(value(r, "secondary.ao.rays"), 4 * hits);
      EXPECT_GT(value(r, "secondary.ao.occluded"), 0);
      EXPECT_GT(value(r, "secondary.shadow.occluded"), 0);
      for (const char* kind : {"shadow", "ao"}) {
        EXPECT_EQ(value(r, fmt::format("secondary.{}.reference.match_fraction", kind)), 1.0);
        EXPECT_GE(value(r, fmt::format("secondary.{}.embree.agree_fraction", kind)), 0.9999);
      }
      // The primary figures are the first launch's; the second launch's are its own.
      EXPECT_EQ(r.stats.at("firmware.lane_instructions").at("total").get<double>(),
                plain.stats.at("firmware.lane_instructions").at("total").get<double>());
      EXPECT_EQ(r.stats.at("firmware.lane_instructions").at("total").get<double>() +
                    r.stats.at("secondary.lane_instructions").at("total").get<double>(),
                value(r, "simt.lane_instructions"));
      EXPECT_GT(value(r, "secondary.cycles"), 0);
      if (std::string(kernel).rfind("grug", 0) == 0) {
        EXPECT_GT(value(r, "secondary.ao.grug_iterations"), 0);
      }
      // Both structures answer the same occlusion question.
      double& o = occluded[std::string(mode) == "timed"];
      const double n = value(r, "secondary.ao.occluded") + value(r, "secondary.shadow.occluded");
      if (o == 0)
        o = n;
      EXPECT_EQ(n, o);
    }
}

TEST(Frame, AFaultingKernelStillWritesTheResults) {
  // A runaway limit far below the frame's work: the kernel faults, the host program reports it.
  const CliRun r =
      grugsim_run("runaway", scene("cornell_box.glb") + " --grid 128 --width 32 --height 32 "
                                                        "--set simt.max_instructions=500");
  EXPECT_EQ(r.status, 3) << r.log; // STATUS_INCOMPLETE
  EXPECT_NE(r.log.find("instruction limit"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("frame: kernel fault: LIMIT"), std::string::npos) << r.log;
  ASSERT_FALSE(r.stats.empty());
  EXPECT_EQ(value(r, "simt.faults"), 1);
  EXPECT_TRUE(fs::exists(r.out / "image.png"));
  EXPECT_LT(value(r, "reference.match_fraction"), 1.0);
}

} // namespace

namespace {

// The host program on its own: with no scene in memory it refuses the boot descriptor, says
// why on the UART and exits with code 2 through sim-control; no kernel is launched.
TEST(FrameHost, RefusesAMissingBootDescriptor) {
  vp::Config config;
  vp::StatGroup stats("");
  platform::Platform soc("platform", config, stats);
  auto elf = std::make_shared<cpu::ElfImage>(
      cpu::ElfImage::load_file(GRUG_BINARY_DIR "/firmware/frame/frame.elf"));
  const frame::FrameOutputs out = frame::run_frame(soc, scene::MemoryImage(), elf, nullptr);
  EXPECT_TRUE(out.exited);
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_NE(out.uart_text.find("boot descriptor at 0x90000000: bad magic"), std::string::npos)
      << out.uart_text;
  EXPECT_TRUE(out.hits.empty());
  EXPECT_EQ(soc.simt.cluster().kernel().threads, 0u);
}

} // namespace
