#pragma once
/// Compiled-scene cache of `grugsim run` (run.scene_cache, docs/scene.md): one file per key in a
/// folder, holding a CompiledScene and, for the GrUG kernel, the GrugStructure, so that a later
/// run of the same scene skips loading and building. Entries are written to a temporary file and
/// renamed into place (safe under concurrent writers); a truncated, corrupt or foreign entry is a
/// warning and a miss, never wrong data.

#include "scenes/grug_builder.h"
#include "scenes/kd_builder.h"
#include "scenes/scene_compiler.h"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace scene {

/// 64-bit XXH64 of `size` bytes (Collet's xxHash, the reference algorithm and constants).
uint64_t xxh64(const void* data, size_t size, uint64_t seed);

/// 128 bits identifying an entry: two XXH64 lanes (different seeds) over the key material.
struct SceneCacheKey {
  uint64_t lo = 0;
  uint64_t hi = 0;
  bool operator==(const SceneCacheKey& o) const { return lo == o.lo && hi == o.hi; }
  std::string hex() const; ///< 32 hex digits, hi first
};

/// What one entry holds.
struct CachedScene {
  CompiledScene cs;
  std::optional<GrugStructure> grug; ///< set for a GrUG-kernel entry
};

class SceneCache {
public:
  /// Bumped whenever the file layout or any stored structure's meaning changes.
  static constexpr uint32_t FORMAT_VERSION = 1;

  /// The key of a scene: both lanes hash key material made of, in this order, FORMAT_VERSION;
  /// the running executable's bytes (/proc/self/exe, read once per process: another build never
  /// shares an entry); the scene file's bytes and those of every external buffer file its glTF
  /// JSON names (each file by its size and two-lane digest); the KdBuildParams; and, when `grug`
  /// is given (a GrUG-kernel entry), its grid, hash entry size, cell order and kd parameters,
  /// else a marker of a kd-only entry. So the kd-tree and the GrUG kernel keep
  /// separate entries, one per (scene, kd parameters, grid, cell order). The scene's path is not
  /// in the key. Throws SceneError when the scene file cannot be read, and for GrUG parameters
  /// with BVH subtrees (GrugParams::subtree), which entries do not hold yet.
  static SceneCacheKey key(const std::string& scene_path, const KdBuildParams& kd,
                           const GrugParams* grug);

  /// The cache in folder `dir`, made if missing; when it cannot be made (or is not a writable
  /// folder) a warning goes to stderr and ok() is false.
  explicit SceneCache(std::string dir);
  bool ok() const { return m_ok; }
  /// The entry file of `key` in the folder.
  std::string path(const SceneCacheKey& key) const;

  /// The entry of `key` (with a GrugStructure when `with_grug`); nullopt when there is none. A
  /// truncated, corrupt or foreign entry, or one that cannot be read, is a warning on stderr
  /// naming the file, then nullopt.
  std::optional<CachedScene> load(const SceneCacheKey& key, bool with_grug) const;
  /// Writes the entry of `key` (`grug` null: a kd-only entry) to a unique temporary file in the
  /// folder, then renames it over path(key). False, after a warning naming the file and with no
  /// temporary file left, when it cannot; false after a warning for a structure with BVH
  /// subtrees.
  bool store(const SceneCacheKey& key, const CompiledScene& cs, const GrugStructure* grug) const;

private:
  std::string m_dir;
  bool m_ok = false;
};

} // namespace scene
