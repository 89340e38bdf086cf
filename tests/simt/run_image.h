#pragma once
/// Runs a kernel image of the build's firmware/simt/tests on the small test cluster
/// (small_params.h, on tests/support/simt/cluster_rig.h) and reads its results back: what the
/// ISA tests on SIMT lanes share.

#include "models/simt/simt_cluster.h"
#include "tests/simt/small_params.h"
#include "tests/support/simt/cluster_rig.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace simt::test {

struct ImageRun {
  bool done = false;           ///< the launch completed (a gtest failure says why not)
  std::vector<uint32_t> words; ///< the result words, read after the launch
  SimtCluster::KernelSummary kernel;
  std::string stats;       ///< the cluster's statistics (JSON) after the launch
  uint64_t translated = 0; ///< runs the cluster translated to host code

  /// The result words as objects of type T, back to back.
  template <typename T>
  std::vector<T> as() const {
    std::vector<T> out(words.size() * 4 / sizeof(T));
    std::memcpy(out.data(), words.data(), out.size() * sizeof(T));
    return out;
  }
};

/// Launches `threads` threads of firmware/simt/tests/`image`.elf at its ELF entry with
/// ARG_PTR = `results`, after filling the `words` result words there with `sentinel`;
/// `translate`: simt.translate.
inline ImageRun run_image(const std::string& image, Reconvergence policy, bool timed,
                          uint32_t threads, uint32_t results, uint32_t words,
                          uint32_t sentinel = 0xa5a5a5a5u, bool translate = true) {
  SimtParams p = small_params(policy);
  p.timed = timed;
  p.translate = translate;
  ClusterRig rig(p,
                 std::make_shared<const cpu::ElfImage>(cpu::ElfImage::load_file(
                     GRUG_BINARY_DIR "/firmware/simt/tests/" + image + ".elf")),
                 8u << 20);
  for (uint32_t w = 0; w < words; ++w)
    rig.mem.write32(results + 4 * w, sentinel);
  rig.cluster.launch(rig.elf->entry(), results, threads);
  rig.cluster.run_to_completion();
  ImageRun r;
  r.done = rig.cluster.state() == SimtCluster::State::DONE;
  if (!r.done)
    ADD_FAILURE() << image << ": the launch did not complete: "
                  << (rig.cluster.fault() ? rig.cluster.fault()->report.to_string()
                                          : "no fault report");
  r.words.resize(words);
  for (uint32_t w = 0; w < words; ++w)
    r.words[w] = rig.mem.read32(results + 4 * w);
  r.kernel = rig.cluster.kernel();
  r.stats = rig.cluster.stats().to_json().dump();
  r.translated = rig.cluster.translated_runs();
  return r;
}

} // namespace simt::test
