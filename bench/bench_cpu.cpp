/// Host-core speed: runs the shared ray-traversal-like benchmark (bench_check.elf, ~421 M
/// RV32IMF instructions) on the host core in functional mode and prints MIPS, then times the
/// same C compiled for the host (bench_native) for the ratio.
/// Usage: bench_cpu [BENCH_ELF [BENCH_NATIVE]] (defaults: the build's copy of the shared bench).

#include "models/platform/elf_run.h"

#include <systemc>

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>

namespace {

#ifdef GRUG_SHARED_BENCH_DIR
const char* const DEFAULT_DIR = GRUG_SHARED_BENCH_DIR;
#else
const char* const DEFAULT_DIR = ".";
#endif

} // namespace

int sc_main(int argc, char* argv[]) {
  const std::string elf = argc > 1 ? argv[1] : std::string(DEFAULT_DIR) + "/bench_check.elf";
  const std::string native = argc > 2 ? argv[2] : std::string(DEFAULT_DIR) + "/bench_native";

  platform::ElfRunOptions opts;
  opts.elf_path = elf;
  platform::ElfRunResult r;
  try {
    r = platform::run_elf(opts);
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_cpu: {}\n", e.what());
    return EXIT_FAILURE;
  }
  if (r.stop != host::HostCore::Stop::EXIT || r.exit_code != 0) {
    fmt::print(stderr, "bench_cpu: {} did not pass (exit {}{})\n", elf, r.exit_code,
               r.fault ? ", " + r.fault->to_string() : std::string());
    return EXIT_FAILURE;
  }
  fmt::print("host core (functional, DMI, 1 us quantum): {} instructions\n", r.instructions);
  fmt::print("  wall {:.3f} s -> {:.1f} MIPS; CPU {:.3f} s -> {:.1f} MIPS\n", r.host_seconds,
             r.mips(), r.cpu_seconds, r.cpu_mips());

  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(native.c_str());
  const double native_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rusage children{};
  getrusage(RUSAGE_CHILDREN, &children);
  const double native_cpu = static_cast<double>(children.ru_utime.tv_sec) +
                            static_cast<double>(children.ru_utime.tv_usec) * 1e-6;
  if (status != 0 || !WIFEXITED(status)) {
    fmt::print(stderr, "bench_cpu: {} failed (status {})\n", native, status);
    return EXIT_FAILURE;
  }
  fmt::print("native (same C, host gcc -O2): wall {:.3f} s, CPU {:.3f} s\n", native_s, native_cpu);
  fmt::print("simulation / native: {:.1f}x (wall), {:.1f}x (CPU)\n", r.host_seconds / native_s,
             native_cpu > 0 ? r.cpu_seconds / native_cpu : 0.0);
  fmt::print("reference on this machine kind: Spike 63 MIPS, riscv-vp 54 MIPS\n");
  return EXIT_SUCCESS;
}

/// The banner of SystemC is printed before sc_main runs; hide it.
int main(int argc, char* argv[]) {
  setenv("SYSTEMC_DISABLE_COPYRIGHT_MESSAGE", "1", 0);
  return sc_core::sc_elab_and_sim(argc, argv);
}
