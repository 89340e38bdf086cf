/// SIMT cluster speed. Two kernels on the default geometry (30 cores x 4 warps x 16 lanes):
/// k_rays (firmware/simt/bench/bench_kernels.c: one pseudo-random ray per thread through a split
/// tree with a small stack and triangle tests per leaf) and k_all (the test kernels' mix of
/// nested if/else, loops, early returns, recursion, a jump-table switch and FP). Prints
/// simulated lane-instructions per host second in functional mode (both reconvergence
/// policies, SimtCluster on flat DMI memory) and timed mode (SimtDevice behind a vp::Router
/// and a banked vp::Memory, transactions timed at the cores' cycles; both rigs are the SIMT
/// tests' own, tests/support/simt/), SIMT efficiency, and the ratio to the same C compiled
/// natively (the median of --repeat runs); every lane's result is checked against it.
/// --reference also runs the timed kernels with a quantum of one cycle (all cores in
/// lockstep) and prints the cycles and mean load latency of the default quantum against it.
/// A functional or timed row is the median of --repeat launches of the kernel (default 5) on
/// the same cluster (device) and memory (the image and inputs written again before each), after
/// one launch that warms the host caches and the memory's pages; it also prints the fastest
/// launch. The launches must count the same instructions and cycles. Each measured launch
/// follows one native run of its kernel, and the row prints the median and range of the
/// launches' ratios to the run just before them: the machine's slow stretches outlast a
/// launch, so that ratio changes less with them than the seconds do.
///
/// Usage: bench_simt [--threads N] [--width W] [--quantum CYCLES] [--interleave CYCLES]
///                   [--reference]
///                   [--ref-threads N] [--kernel rays|all] [--policy ipdom|minsp_pc]
///                   [--mode functional|timed] [--repeat N] [--interpreted]
/// (--policy: the functional runs of one policy only; --mode: only functional or timed runs;
/// --interpreted: also the IPDOM functional row with simt.translate off, "functional interp.").

#include "firmware/simt/bench/bench_funcs.h"
#include "firmware/simt/tests/kernel_funcs.h"
#include "models/simt/generated/simt_regs.h"
#include "models/simt/simt_cluster.h"
#include "models/simt/simt_device.h"
#include "tests/support/simt/cluster_rig.h"
#include "tests/support/simt/timed_rig.h"
#include "tlm/memory.h"

#include <fmt/format.h>
#include <systemc>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace {

namespace rdl = simt::simt_regs;
using Clock = std::chrono::steady_clock;
using Writer = std::function<void(uint32_t addr, const void* data, uint32_t size)>;

constexpr uint32_t ARGS = 0x80100000u, IN = 0x80200000u, NODES = 0x80200000u, TRIS = 0x80210000u,
                   OUT = 0x80400000u;
constexpr uint32_t BENCH_SEED = 7;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

uint32_t k_all_input(uint32_t t) {
  return (t * 2654435761u) % 5000u;
}

/// One benchmark kernel: its image, how to lay out its data, and the native computation.
struct Kernel {
  std::string name;
  std::shared_ptr<const cpu::ElfImage> elf;
  std::string entry;
  uint32_t results; // words per thread at OUT
  std::function<void(const Writer&, uint32_t threads)> setup;
  std::function<void(uint32_t threads, std::vector<uint32_t>& out)> native;
};

struct Options {
  uint32_t threads = 30720;
  uint32_t width = 192;
  uint64_t quantum = simt::SimtDeviceParams::DEFAULT_QUANTUM_CYCLES;
  uint64_t interleave = simt::SimtParams{}.interleave_cycles; // simt.interleave_cycles
  bool reference = false;
  bool interpreted = false; // also the IPDOM functional row with simt.translate off
  uint32_t ref_threads = 7680;
  std::string only;
  std::string policy;  // functional runs: empty for both
  std::string mode;    // empty for both
  uint32_t repeat = 5; // functional launches per row (after one to warm up)
};

std::vector<Kernel> make_kernels(const Options& o) {
  const auto load = [](const std::string& path) {
    return std::make_shared<const cpu::ElfImage>(cpu::ElfImage::load_file(path));
  };
  auto tree = std::make_shared<std::vector<BtNode>>(BT_NODES);
  auto tris = std::make_shared<std::vector<BtTri>>(BT_TRIS);
  bt_build(tree->data(), tris->data(), BENCH_SEED);
  const uint32_t width = o.width;
  const auto ray_args = [width](uint32_t threads) {
    // One pixel per thread: width x ceil(threads / width), 4x4 pixel tiles per warp.
    const uint32_t height = (threads + width - 1) / width;
    return BtArgs{NODES,     TRIS, OUT, threads, BT_RAYS_CAMERA, width, (height + 3) / 4 * 4,
                  BENCH_SEED};
  };
  std::vector<Kernel> ks;
  ks.push_back({"k_rays", load(GRUG_BINARY_DIR "/firmware/simt/bench/simt_bench_kernels.elf"),
                "k_rays_entry", BT_RESULTS,
                [=](const Writer& w, uint32_t threads) {
                  const BtArgs a = ray_args(threads);
                  w(ARGS, &a, sizeof a);
                  w(NODES, tree->data(), uint32_t(tree->size() * sizeof(BtNode)));
                  w(TRIS, tris->data(), uint32_t(tris->size() * sizeof(BtTri)));
                },
                [=](uint32_t threads, std::vector<uint32_t>& out) {
                  const BtArgs a = ray_args(threads);
                  out.assign(size_t{threads} * BT_RESULTS, 0);
                  for (uint32_t t = 0; t < threads; ++t)
                    bt_thread(&a, tree->data(), tris->data(), t, &out[size_t{t} * BT_RESULTS]);
                }});
  ks.push_back({"k_all", load(GRUG_BINARY_DIR "/firmware/simt/tests/simt_test_kernels.elf"),
                "k_all_entry", KERNEL_RESULTS,
                [](const Writer& w, uint32_t threads) {
                  const KernelArgs a{IN, OUT, threads, 0};
                  w(ARGS, &a, sizeof a);
                  for (uint32_t t = 0; t < threads; ++t) {
                    const uint32_t v = k_all_input(t);
                    w(IN + 4 * t, &v, 4);
                  }
                },
                [](uint32_t threads, std::vector<uint32_t>& out) {
                  out.assign(size_t{threads} * KERNEL_RESULTS, 0);
                  for (uint32_t t = 0; t < threads; ++t)
                    kernel_compute(t, k_all_input(t), &out[size_t{t} * KERNEL_RESULTS]);
                }});
  if (!o.only.empty())
    ks.erase(std::remove_if(ks.begin(), ks.end(),
                            [&](const Kernel& k) { return k.name != "k_" + o.only; }),
             ks.end());
  return ks;
}

/// Compares every result word with the native one; prints the first difference.
bool check(const Kernel& k, const std::vector<uint32_t>& expect,
           const std::function<uint32_t(uint32_t)>& read, const std::string& run) {
  for (size_t i = 0; i < expect.size(); ++i) {
    const uint32_t got = read(OUT + 4 * static_cast<uint32_t>(i));
    if (got != expect[i]) {
      fmt::print(stderr, "bench_simt: {} {}: thread {} word {} is {:#x}, native {:#x}\n", k.name,
                 run, i / k.results, i % k.results, got, expect[i]);
      return false;
    }
  }
  return true;
}

struct Figures {
  uint64_t warp = 0, lane = 0, cycles = 0;
  double efficiency = 0, seconds = 0, load_latency = 0;
  uint32_t runs = 1;       // launches measured (seconds: their median)
  double best_seconds = 0; // the fastest of them
  // Each launch's seconds over those of the native run just before it: median and range.
  double ratio = 0, ratio_lo = 0, ratio_hi = 0;

  /// Sets the measured figures from the launches' seconds and the native runs' before them.
  void measured(std::vector<double> times, const std::vector<double>& native) {
    if (times.empty())
      return;
    std::vector<double> r(times.size());
    for (size_t i = 0; i < times.size(); ++i)
      r[i] = times[i] / native[i];
    std::sort(times.begin(), times.end());
    std::sort(r.begin(), r.end());
    runs = static_cast<uint32_t>(times.size());
    seconds = times[times.size() / 2];
    best_seconds = times.front();
    ratio = r[r.size() / 2];
    ratio_lo = r.front();
    ratio_hi = r.back();
  }
};

/// Host seconds of one native run of `k` on `threads` threads (results in `out`).
double native_seconds(const Kernel& k, uint32_t threads, std::vector<uint32_t>& out) {
  const auto t0 = Clock::now();
  k.native(threads, out);
  return seconds_since(t0);
}

void print_row(const std::string& kernel, const std::string& mode, const Figures& f,
               double native_s) {
  fmt::print("{:7} {:19}: {:9} warp insns {:10} lane insns  eff {:.3f}  {:8} cycles  "
             "{:.3f} s  {:6.1f} M lane-insn/s  {:6.0f}x native\n",
             kernel, mode, f.warp, f.lane, f.efficiency, f.cycles, f.seconds,
             double(f.lane) / f.seconds / 1e6, f.seconds / native_s);
  if (f.runs > 1)
    fmt::print("{:7} {:19}: median of {} launches; fastest {:.3f} s, {:.1f} M lane-insn/s; "
               "each against the native run before it: {:.1f}x ({:.1f}-{:.1f})\n",
               kernel, "", f.runs, f.best_seconds, double(f.lane) / f.best_seconds / 1e6, f.ratio,
               f.ratio_lo, f.ratio_hi);
}

/// Runs `k` on device `i` of `rig` (from its host's script); returns false on a fault or a
/// wrong result.
bool run_timed(simt::test::TimedRig& rig, size_t i, const Kernel& k, uint32_t threads,
               const std::vector<uint32_t>& expect, Figures& f) {
  rig.load(*k.elf);
  k.setup([&rig](uint32_t a, const void* d, uint32_t n) { rig.write(a, d, n); }, threads);
  simt::SimtDevice& dev = *rig.devs[i];
  dev.load_image(k.elf);
  const auto t0 = Clock::now();
  rig.launch_and_wait(i, *k.elf->symbol_address(k.entry), ARGS, threads,
                      rdl::IRQ_ENABLE_DONE_MASK | rdl::IRQ_ENABLE_FAULT_MASK);
  f.seconds = seconds_since(t0);
  const uint32_t status = rig.status(i);
  rig.acknowledge(i, rdl::IRQ_STATUS_DONE_MASK | rdl::IRQ_STATUS_FAULT_MASK);
  const auto& s = dev.cluster().kernel();
  f.warp = s.warp_instructions;
  f.lane = s.lane_instructions;
  f.efficiency = s.efficiency(dev.cluster().params().warp_size);
  f.cycles = dev.cluster().kernel_cycles();
  f.load_latency = s.mean_load_latency();
  if (status != rdl::STATUS_DONE_MASK) {
    fmt::print(stderr, "bench_simt: {} did not complete (STATUS {:#x})\n", k.name, status);
    return false;
  }
  return check(
      k, expect, [&rig](uint32_t a) { return rig.read32(a); }, "timed");
}

bool parse(int argc, char* argv[], Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const auto number = [&](uint64_t& v) {
      const char* s = value();
      char* end = nullptr;
      if (!s || (v = std::strtoull(s, &end, 0), *end) || v == 0) {
        fmt::print(stderr, "bench_simt: {} needs a positive number\n", a);
        return false;
      }
      return true;
    };
    uint64_t v = 0;
    if (a == "--threads" || a == "--width" || a == "--quantum" || a == "--interleave" ||
        a == "--ref-threads" || a == "--repeat") {
      if (!number(v))
        return false;
      if (a == "--width" && v % 4) {
        fmt::print(stderr, "bench_simt: --width must be a multiple of 4\n");
        return false;
      }
      if ((a == "--quantum" || a == "--interleave") && v == 0) {
        fmt::print(stderr, "bench_simt: {} must be at least 1\n", a);
        return false;
      }
      if (a == "--quantum")
        o.quantum = v;
      else if (a == "--interleave")
        o.interleave = v;
      else
        (a == "--threads"  ? o.threads
         : a == "--width"  ? o.width
         : a == "--repeat" ? o.repeat
                           : o.ref_threads) = static_cast<uint32_t>(v);
    } else if (a == "--reference") {
      o.reference = true;
    } else if (a == "--interpreted") {
      o.interpreted = true;
    } else if (a == "--kernel") {
      const char* s = value();
      if (!s || (std::string(s) != "rays" && std::string(s) != "all")) {
        fmt::print(stderr, "bench_simt: --kernel takes rays or all\n");
        return false;
      }
      o.only = s;
    } else if (a == "--policy" || a == "--mode") {
      const char* s = value();
      const std::string word = s ? s : "";
      const bool good = a == "--policy" ? word == "ipdom" || word == "minsp_pc"
                                        : word == "functional" || word == "timed";
      if (!good) {
        fmt::print(stderr, "bench_simt: {} takes {}\n", a,
                   a == "--policy" ? "ipdom or minsp_pc" : "functional or timed");
        return false;
      }
      (a == "--policy" ? o.policy : o.mode) = word;
    } else {
      fmt::print(stderr, "usage: bench_simt [--threads N] [--width W] [--quantum CYCLES] "
                         "[--interleave CYCLES] [--reference] "
                         "[--ref-threads N] [--kernel rays|all] [--policy ipdom|minsp_pc] "
                         "[--mode functional|timed] [--repeat N] [--interpreted]\n");
      return false;
    }
  }
  return true;
}

} // namespace

int sc_main(int argc, char* argv[]) {
  Options o;
  if (!parse(argc, argv, o))
    return EXIT_FAILURE;
  std::vector<Kernel> kernels;
  try {
    kernels = make_kernels(o);
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_simt: {}\n", e.what());
    return EXIT_FAILURE;
  }
  bool ok = true;
  std::vector<double> native_s(kernels.size());
  std::vector<std::vector<uint32_t>> expect(kernels.size());
  for (size_t i = 0; i < kernels.size(); ++i) {
    std::vector<double> times; // the median of as many runs as a functional row has
    for (uint32_t run = 0; run < o.repeat; ++run)
      times.push_back(native_seconds(kernels[i], o.threads, expect[i]));
    std::sort(times.begin(), times.end());
    native_s[i] = times[times.size() / 2];
    fmt::print("{:7} native             : {} threads in {:.4f} s\n", kernels[i].name, o.threads,
               native_s[i]);
  }

  // Functional: the cluster on flat DMI memory, as fast as it goes.
  for (size_t i = 0; i < kernels.size(); ++i) {
    const Kernel& k = kernels[i];
    // (IPDOM, translated runs); --interpreted: (IPDOM, simt.translate off) too; (MinSP-PC).
    const std::pair<simt::Reconvergence, bool> rows[] = {{simt::Reconvergence::IPDOM, true},
                                                         {simt::Reconvergence::IPDOM, false},
                                                         {simt::Reconvergence::MINSP_PC, true}};
    for (const auto& [policy, translate] : rows) {
      if (o.mode == "timed" ||
          (!o.policy.empty() && (o.policy == "ipdom") != (policy == simt::Reconvergence::IPDOM)) ||
          (!translate && !o.interpreted))
        continue;
      simt::SimtParams p;
      p.reconvergence = policy;
      p.translate = translate;
      // Flat DMI memory without traffic statistics.
      simt::test::ClusterRig rig(p, k.elf, 16u << 20, /*counts_traffic=*/false);
      simt::test::SimtTestMemory& mem = rig.mem;
      simt::SimtCluster& cluster = rig.cluster;
      const Writer w = [&](uint32_t a, const void* d, uint32_t n) { mem.write(a, d, n); };
      Figures f;
      std::vector<double> times, native;
      std::vector<uint32_t> scratch;
      bool done = true;
      for (uint32_t run = 0; run <= o.repeat && done; ++run) {
        mem.load(*k.elf);
        k.setup(w, o.threads);
        const double native_before = native_seconds(k, o.threads, scratch);
        const auto t0 = Clock::now();
        cluster.launch(*k.elf->symbol_address(k.entry), ARGS, o.threads);
        cluster.run_to_completion();
        const double seconds = seconds_since(t0);
        done = cluster.state() == simt::SimtCluster::State::DONE;
        const auto& s = cluster.kernel();
        if (run == 0) { // warm-up: its counts are the ones every launch must repeat
          f.warp = s.warp_instructions;
          f.lane = s.lane_instructions;
          f.efficiency = s.efficiency(p.warp_size);
          f.cycles = cluster.kernel_cycles();
          continue;
        }
        if (s.warp_instructions != f.warp || s.lane_instructions != f.lane ||
            cluster.kernel_cycles() != f.cycles) {
          fmt::print(stderr, "bench_simt: {} launch {} counted differently\n", k.name, run);
          ok = false;
        }
        times.push_back(seconds);
        native.push_back(native_before);
      }
      if (!done)
        fmt::print(stderr, "bench_simt: {} did not complete\n", k.name);
      f.measured(times, native);
      const std::string mode = policy == simt::Reconvergence::MINSP_PC ? "functional minsp_pc"
                               : translate                             ? "functional ipdom"
                                                                       : "functional interp.";
      ok &= done && check(
                        k, expect[i], [&](uint32_t a) { return mem.read32(a); }, mode);
      print_row(k.name, mode, f, native_s[i]);
    }
  }

  // Timed: SimtDevices on a bus and banked memory; the default quantum and the reference.
  if (o.mode == "functional")
    return ok ? EXIT_SUCCESS : EXIT_FAILURE;
  std::vector<uint64_t> quanta{o.quantum};
  if (o.reference)
    quanta.push_back(1);
  vp::Memory::Params memory;
  memory.size = 0x10000000u; // up to the top of the stack region
  std::vector<simt::SimtDeviceParams> devices;
  for (const uint64_t quantum : quanta) {
    simt::SimtDeviceParams p;
    p.cluster.timed = true;
    p.cluster.interleave_cycles = o.interleave;
    p.quantum_cycles = quantum;
    devices.push_back(p);
  }
  simt::test::TimedRig rig(memory, devices);
  rig.host.script = [&](vp_test::RegisterInitiator&) {
    for (size_t i = 0; i < kernels.size(); ++i) {
      const Kernel& k = kernels[i];
      // Like a functional row: a warm-up launch, then the median of --repeat launches.
      Figures f;
      ok &= run_timed(rig, 0, k, o.threads, expect[i], f);
      std::vector<double> times, native;
      std::vector<uint32_t> scratch;
      for (uint32_t run = 0; run < o.repeat; ++run) {
        Figures g;
        native.push_back(native_seconds(k, o.threads, scratch));
        ok &= run_timed(rig, 0, k, o.threads, expect[i], g);
        if (g.warp != f.warp || g.lane != f.lane || g.cycles != f.cycles ||
            g.load_latency != f.load_latency) {
          fmt::print(stderr, "bench_simt: {} timed launch {} counted differently\n", k.name,
                     run + 1);
          ok = false;
        }
        times.push_back(g.seconds);
      }
      f.measured(times, native);
      const std::string row = fmt::format("timed q={} i={}", o.quantum, o.interleave);
      print_row(k.name, row, f, native_s[i]);
      fmt::print("{:7} {:19}: mean load latency {:.1f} cycles\n", k.name, "", f.load_latency);
      if (!o.reference)
        continue;
      std::vector<uint32_t> ref_expect;
      k.native(o.ref_threads, ref_expect);
      Figures q, r;
      ok &= run_timed(rig, 0, k, o.ref_threads, ref_expect, q);
      ok &= run_timed(rig, 1, k, o.ref_threads, ref_expect, r);
      const double ref_native = native_s[i] * o.ref_threads / o.threads;
      print_row(k.name, row, q, ref_native);
      print_row(k.name, "timed q=1 (ref)", r, ref_native);
      fmt::print("{:7} {:19}: {} threads: cycles {} vs {} ({:+.2f} %), mean load latency "
                 "{:.2f} vs {:.2f} cycles ({:+.2f} %)\n",
                 k.name, "reference", o.ref_threads, q.cycles, r.cycles,
                 100.0 * (double(q.cycles) - double(r.cycles)) / double(r.cycles), q.load_latency,
                 r.load_latency, 100.0 * (q.load_latency - r.load_latency) / r.load_latency);
    }
    sc_core::sc_stop();
  };
  sc_core::sc_start();
  return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}

/// The banner of SystemC is printed before sc_main runs; hide it.
int main(int argc, char* argv[]) {
  setenv("SYSTEMC_DISABLE_COPYRIGHT_MESSAGE", "1", 0);
  return sc_core::sc_elab_and_sim(argc, argv);
}
