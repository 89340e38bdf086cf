/// `grugsim kernel`, end to end: the built grugsim runs the SIMT test kernels
/// (firmware/simt/tests/test_kernels.c) with their inputs loaded from files; the dumped results are
/// compared with the same C compiled natively (kernel_funcs.h), and the exit status, the
/// report on stderr and the stats keys are checked. Each TEST is its own process.

#include "firmware/simt/tests/kernel_funcs.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

constexpr uint32_t ARGS = 0x80100000u;
constexpr uint32_t IN = 0x80101000u;
constexpr uint32_t OUT = 0x80200000u;

const std::string GRUGSIM = std::string(GRUG_BINARY_DIR) + "/grugsim";
const std::string KERNELS =
    std::string(GRUG_BINARY_DIR) + "/firmware/simt/tests/simt_test_kernels.elf";

uint32_t input(uint32_t t) {
  return (t * 2654435761u) % 3000u;
}

struct CliRun {
  int status = -1;
  std::string err; ///< stderr
  fs::path dir;    ///< the test's own folder
};

/// A fresh folder for the current test.
fs::path test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(GRUG_BINARY_DIR) / "tests" / "cli" / "kernel" / info->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_words(const fs::path& path, const std::vector<uint32_t>& words) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(words.data()),
          static_cast<std::streamsize>(words.size() * sizeof(uint32_t)));
}

std::vector<uint32_t> read_words(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(f)),
                                std::istreambuf_iterator<char>());
  std::vector<uint32_t> words(bytes.size() / 4);
  std::copy(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(words.size() * 4),
            reinterpret_cast<char*>(words.data()));
  return words;
}

CliRun grugsim(const fs::path& dir, const std::string& args) {
  CliRun r;
  r.dir = dir;
  const fs::path err = dir / "stderr.txt";
  const std::string cmd = "'" + GRUGSIM + "' kernel " + args + " >'" +
                          (dir / "stdout.txt").string() + "' 2>'" + err.string() + "'";
  const int raw = std::system(cmd.c_str());
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream f(err);
  r.err.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  return r;
}

/// k_all on `n` threads with KernelArgs and the inputs loaded from files, the results dumped,
/// in folder `dir`; `args`: where the KernelArgs go (--arg and --load), a number or a symbol.
CliRun run_k_all_in(const fs::path& dir, uint32_t n, const std::string& extra,
                    const std::string& args_at = std::to_string(ARGS)) {
  fs::create_directories(dir);
  std::vector<uint32_t> in(n);
  for (uint32_t t = 0; t < n; ++t)
    in[t] = input(t);
  write_words(dir / "in.bin", in);
  write_words(dir / "args.bin", {IN, OUT, n, 0});
  const std::string args =
      "'" + KERNELS + "' --entry k_all_entry --threads " + std::to_string(n) + " --arg " + args_at +
      " --load " + args_at + "='" + (dir / "args.bin").string() + "' --load " + std::to_string(IN) +
      "='" + (dir / "in.bin").string() + "' --dump " + std::to_string(OUT) + ":" +
      std::to_string(n * KERNEL_RESULTS * 4) + "='" + (dir / "out.bin").string() + "' --stats '" +
      (dir / "stats.json").string() + "' " + extra;
  return grugsim(dir, args);
}

/// run_k_all_in() in the current test's fresh folder.
CliRun run_k_all(uint32_t n, const std::string& extra) {
  return run_k_all_in(test_dir(), n, extra);
}

void expect_k_all_results(const CliRun& r, uint32_t n) {
  const std::vector<uint32_t> out = read_words(r.dir / "out.bin");
  ASSERT_EQ(out.size(), n * KERNEL_RESULTS);
  for (uint32_t t = 0; t < n; ++t) {
    uint32_t expect[KERNEL_RESULTS];
    kernel_compute(t, input(t), expect);
    for (uint32_t i = 0; i < KERNEL_RESULTS; ++i)
      ASSERT_EQ(out[t * KERNEL_RESULTS + i], expect[i]) << "thread " << t << " result " << i;
  }
}

nlohmann::json read_stats(const CliRun& r) {
  std::ifstream f(r.dir / "stats.json");
  EXPECT_TRUE(f.good()) << "no stats.json";
  return f.good() ? nlohmann::json::parse(f) : nlohmann::json::object();
}

double value(const nlohmann::json& stats, const std::string& key) {
  EXPECT_TRUE(stats.contains(key)) << key;
  return stats.contains(key) ? stats.at(key).at("value").get<double>() : -1.0;
}

/// The first key ending in `suffix` under simt. (simt.simt.* is becoming simt.*).
double simt_value(const nlohmann::json& stats, const std::string& suffix) {
  for (const std::string& key : {"simt." + suffix, "simt.simt." + suffix})
    if (stats.contains(key))
      return stats.at(key).at("value").get<double>();
  ADD_FAILURE() << "no simt stat " << suffix;
  return -1.0;
}

/// Kernel launches: simt.launches (simt.simt.kernels before the rename).
double simt_launches(const nlohmann::json& stats) {
  for (const char* key : {"simt.launches", "simt.simt.kernels"})
    if (stats.contains(key) && stats.at(key).contains("value"))
      return stats.at(key).at("value").get<double>();
  ADD_FAILURE() << "no simt launch count";
  return -1.0;
}

void expect_summary(const CliRun& r, const nlohmann::json& stats, uint32_t n) {
  EXPECT_GT(value(stats, "sim.cycles"), 0.0);
  EXPECT_GE(value(stats, "sim.host_seconds"), 0.0);
  EXPECT_GE(value(stats, "sim.lane_instructions_per_second"), 0.0);
  EXPECT_GT(value(stats, "simt.busy_cycles"), 0.0);
  const double warp = simt_value(stats, "warp_instructions");
  const double lane = simt_value(stats, "lane_instructions");
  EXPECT_GT(warp, 0.0);
  EXPECT_GT(lane, warp); // more than one lane active on average
  EXPECT_EQ(simt_launches(stats), 1.0);
  EXPECT_EQ(value(stats, "host.instructions"), 0.0); // no host program ran
  // "grugsim kernel: k_all_entry[+0x0] at 0x........, N threads: W warp instructions, L lane
  // instructions, SIMT efficiency 0.xxx, C cycles, S s host time, R M lane-instructions/s"
  // (parsed by hand: std::regex trips GCC 12's -Wmaybe-uninitialized under the asan preset).
  const size_t at = r.err.find("grugsim kernel: k_all_entry");
  ASSERT_NE(at, std::string::npos) << r.err;
  const size_t addr = r.err.find(" at 0x", at);
  ASSERT_NE(addr, std::string::npos) << r.err;
  unsigned threads = 0;
  unsigned long long w = 0, l = 0, c = 0;
  double efficiency = -1, seconds = -1, rate = -1;
  ASSERT_EQ(std::sscanf(r.err.c_str() + addr,
                        " at 0x%*x, %u threads: %llu warp instructions, %llu lane instructions, "
                        "SIMT efficiency %lf, %llu cycles, %lf s host time, %lf M "
                        "lane-instructions/s",
                        &threads, &w, &l, &efficiency, &c, &seconds, &rate),
            7)
      << r.err;
  EXPECT_EQ(threads, n);
  EXPECT_EQ(static_cast<double>(w), warp);
  EXPECT_EQ(static_cast<double>(l), lane);
  EXPECT_EQ(static_cast<double>(c), value(stats, "sim.cycles"));
  EXPECT_GT(efficiency, 0.0);
  EXPECT_LE(efficiency, 1.0);
  EXPECT_GE(seconds, 0.0);
  EXPECT_GE(rate, 0.0);
}

TEST(GrugsimKernel, RunsKAllAndDumpsItsResults) {
  const uint32_t n = 100;
  const CliRun r = run_k_all(n, "");
  ASSERT_EQ(r.status, 0) << r.err;
  expect_k_all_results(r, n);
  expect_summary(r, read_stats(r), n);
}

TEST(GrugsimKernel, LoadAndArgTakeASymbol) {
  // The KernelArgs right after the image, at its _end symbol.
  const uint32_t n = 40;
  const fs::path dir = test_dir();
  const CliRun r = run_k_all_in(dir, n, "", "_end");
  ASSERT_EQ(r.status, 0) << r.err;
  expect_k_all_results(r, n);
  const CliRun bad = grugsim(dir, "'" + KERNELS + "' --threads 1 --load no_such_symbol='" +
                                      (dir / "args.bin").string() + "'");
  EXPECT_EQ(bad.status, 2); // STATUS_USAGE
  EXPECT_NE(bad.err.find("--load no_such_symbol="), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("'no_such_symbol': not a number and no such symbol in"), std::string::npos)
      << bad.err;
}

TEST(GrugsimKernel, TimedModeGivesTheSameResults) {
  const uint32_t n = 64;
  const CliRun r = run_k_all(n, "--mode timed --set simt.cores=2");
  ASSERT_EQ(r.status, 0) << r.err;
  expect_k_all_results(r, n);
  const nlohmann::json stats = read_stats(r);
  expect_summary(r, stats, n);
  // The device's busy time is the kernel's, seen by the launcher within its register accesses.
  EXPECT_NEAR(value(stats, "simt.busy_cycles"), value(stats, "sim.cycles"), 4.0);
}

/// What a warp-instruction trace (simt.trace) adds up to.
struct TraceTotals {
  uint64_t lines = 0, lanes = 0, transactions = 0, divergences = 0, exited = 0, launches = 0;
  bool indices_consecutive = true;
  bool cycles_in_order = true; // per core (timed mode)
  bool every_line_has_a_cycle = true;
  std::string first_bad; // the first line that does not parse
};

uint32_t bits(uint64_t v) {
  return static_cast<uint32_t>(__builtin_popcountll(v));
}

TraceTotals read_trace(const fs::path& path) {
  TraceTotals t;
  std::ifstream in(path);
  std::vector<uint64_t> last_cycle(64, 0);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("# launch at 0x", 0) == 0) {
      ++t.launches;
      continue;
    }
    unsigned long long n = 0;
    unsigned core = 0, warp = 0, pc = 0, word = 0;
    if (std::sscanf(line.c_str(), "%llu core %u warp %u 0x%x (0x%x)", &n, &core, &warp, &pc,
                    &word) != 5 ||
        core >= last_cycle.size()) {
      if (t.first_bad.empty())
        t.first_bad = line;
      continue;
    }
    t.indices_consecutive &= n == ++t.lines;
    const auto field = [&](const char* name, int base) -> std::optional<uint64_t> {
      const size_t at = line.find(name);
      if (at == std::string::npos)
        return std::nullopt;
      return std::strtoull(line.c_str() + at + std::strlen(name), nullptr, base);
    };
    const auto lanes = field("  lanes 0x", 16);
    if (!lanes && t.first_bad.empty())
      t.first_bad = line;
    t.lanes += bits(lanes.value_or(0));
    t.transactions += field("  transactions ", 10).value_or(0);
    t.divergences += line.find("  diverged") != std::string::npos;
    t.exited += bits(field("  exited 0x", 16).value_or(0));
    const auto cycle = field("  cycle ", 10);
    t.every_line_has_a_cycle &= cycle.has_value();
    if (cycle) {
      t.cycles_in_order &= *cycle >= last_cycle[core];
      last_cycle[core] = *cycle;
    }
  }
  return t;
}

/// simt.trace in `mode`: the run's results and statistics are those of the same run without
/// it, and its lines add up to them.
void expect_trace_matches_run(const std::string& mode) {
  const uint32_t n = 96;
  const fs::path dir = test_dir();
  const std::string common = "--mode " + mode + " --set simt.cores=2";
  const CliRun plain = run_k_all_in(dir / "plain", n, common);
  const fs::path trace = dir / "trace.txt";
  const CliRun traced =
      run_k_all_in(dir / "traced", n, common + " --set simt.trace='" + trace.string() + "'");
  ASSERT_EQ(plain.status, 0) << plain.err;
  ASSERT_EQ(traced.status, 0) << traced.err;
  expect_k_all_results(traced, n);
  const nlohmann::json a = read_stats(plain), b = read_stats(traced);
  for (const char* key :
       {"simt.warp_instructions", "simt.lane_instructions", "simt.divergences",
        "simt.mem.transactions", "simt.mem.lane_accesses", "sim.cycles",
        "simt.functions.k_all.warp_instructions", "simt.functions.k_all.lane_instructions"})
    EXPECT_EQ(value(a, key), value(b, key)) << key;
  const TraceTotals t = read_trace(trace);
  EXPECT_EQ(t.first_bad, "");
  EXPECT_EQ(t.launches, 1u);
  EXPECT_TRUE(t.indices_consecutive);
  EXPECT_EQ(static_cast<double>(t.lines), value(b, "simt.warp_instructions"));
  EXPECT_EQ(static_cast<double>(t.lanes), value(b, "simt.lane_instructions"));
  EXPECT_EQ(static_cast<double>(t.divergences), value(b, "simt.divergences"));
  EXPECT_EQ(static_cast<double>(t.transactions), value(b, "simt.mem.transactions"));
  EXPECT_EQ(t.exited, n); // every thread exits once
  EXPECT_GT(t.divergences, 0u);
  if (mode == "timed") {
    EXPECT_TRUE(t.every_line_has_a_cycle);
    EXPECT_TRUE(t.cycles_in_order);
  }
}

TEST(GrugsimKernel, TraceHasALinePerWarpInstructionFunctional) {
  expect_trace_matches_run("functional");
}

TEST(GrugsimKernel, TraceHasALinePerWarpInstructionTimed) {
  expect_trace_matches_run("timed");
}

TEST(GrugsimKernel, FaultIsReportedAndStatsStillWritten) {
  const fs::path dir = test_dir();
  const CliRun r = grugsim(dir, "'" + KERNELS + "' --entry k_illegal_entry --threads 32 --stats '" +
                                    (dir / "stats.json").string() + "'");
  EXPECT_EQ(r.status, 3) << r.err; // STATUS_INCOMPLETE
  const size_t at = r.err.find(
      "grugsim kernel: fault: simt core 0 warp 0 lane 5 (thread 5): illegal instruction at 0x");
  ASSERT_NE(at, std::string::npos) << r.err;
  const std::string line = r.err.substr(at, r.err.find('\n', at) - at);
  EXPECT_NE(line.find(" (k_illegal+0x"), std::string::npos) << line;
  EXPECT_NE(line.find("): 0x00000000"), std::string::npos) << line;
  EXPECT_EQ(simt_value(read_stats(r), "faults"), 1.0);
}

TEST(GrugsimKernel, RunawayStopsAtTheInstructionLimit) {
  const fs::path dir = test_dir();
  write_words(dir / "args.bin", {0, OUT, 0, 0});
  const CliRun r =
      grugsim(dir, "'" + KERNELS + "' --entry k_runaway_entry --threads 16 --arg " +
                       std::to_string(ARGS) + " --load " + std::to_string(ARGS) + "='" +
                       (dir / "args.bin").string() + "' --max-instructions 1000");
  EXPECT_EQ(r.status, 3) << r.err; // STATUS_INCOMPLETE
  EXPECT_NE(r.err.find("instruction limit reached"), std::string::npos) << r.err;
}

TEST(GrugsimKernel, UnknownSymbolNamesItAndTheEntries) {
  const CliRun r = grugsim(test_dir(), "'" + KERNELS + "' --entry k_nope --threads 1");
  EXPECT_EQ(r.status, 2); // STATUS_USAGE
  EXPECT_NE(r.err.find("--entry 'k_nope': not a number and no such symbol in"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("k_all_entry"), std::string::npos) << r.err;
}

TEST(GrugsimKernel, BadElfNamesTheFile) {
  const fs::path dir = test_dir();
  write_words(dir / "not_an_elf.bin", {1, 2, 3, 4});
  const CliRun r = grugsim(dir, "'" + (dir / "not_an_elf.bin").string() + "' --threads 1");
  EXPECT_EQ(r.status, 2); // STATUS_USAGE
  EXPECT_NE(r.err.find("not_an_elf.bin"), std::string::npos) << r.err;
}

TEST(GrugsimKernel, BadLoadNamesTheInput) {
  const fs::path dir = test_dir();
  CliRun r = grugsim(dir, "'" + KERNELS + "' --threads 1 --load 0x80100000='" +
                              (dir / "missing.bin").string() + "'");
  EXPECT_EQ(r.status, 2); // STATUS_USAGE
  EXPECT_NE(r.err.find("--load 0x80100000="), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("missing.bin"), std::string::npos) << r.err;
  write_words(dir / "four.bin", {7});
  r = grugsim(dir,
              "'" + KERNELS + "' --threads 1 --load 0x1000='" + (dir / "four.bin").string() + "'");
  EXPECT_EQ(r.status, 2); // STATUS_USAGE
  EXPECT_NE(r.err.find("is not inside global memory"), std::string::npos) << r.err;
  r = grugsim(dir, "'" + KERNELS + "' --threads 1 --load nonsense");
  EXPECT_EQ(r.status, 2); // STATUS_USAGE
  EXPECT_NE(r.err.find("--load nonsense: expected ADDR=FILE (ADDR a number or a symbol)"),
            std::string::npos)
      << r.err;
  r = grugsim(dir, "'" + KERNELS + "' --threads 1 --dump 0x80000000=x.bin");
  EXPECT_EQ(r.status, 2); // STATUS_USAGE
  EXPECT_NE(r.err.find("--dump 0x80000000=x.bin: expected ADDR:BYTES=FILE"), std::string::npos)
      << r.err;
}

} // namespace
