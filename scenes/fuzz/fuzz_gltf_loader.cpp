/// libFuzzer target for the glTF loader: any input must load or throw SceneError, never
/// crash, hang or allocate without bound. Built by the `fuzz` preset (GRUG_BUILD_FUZZERS).

#include "scenes/gltf_loader.h"
#include "scenes/scene_error.h"
#include "tlm/log.h"

#include <cstddef>
#include <cstdint>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool quiet = [] {
    vp::Log::get().set_console_level(vp::LogLevel::ERROR);
    return true;
  }();
  (void)quiet;
  const std::vector<uint8_t> bytes(data, data + size);
  try {
    const scene::Scene s = scene::GltfLoader::load_memory(bytes, "fuzz.glb", "");
    (void)s.bounds();
  } catch (const scene::SceneError&) {
  }
  return 0;
}
