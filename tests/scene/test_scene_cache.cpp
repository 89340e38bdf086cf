/// The compiled-scene cache: entries round-trip bit for bit, keys follow their inputs, damaged
/// entries are misses, concurrent writers leave a valid entry.

#include "scenes/scene_cache.h"
#include "scenes/scene_compiler.h"
#include "scenes/scene_error.h"
#include "tests/scene/random_scene.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

using namespace scene;
namespace fs = std::filesystem;

namespace {

/// A fresh folder per test (ctest runs tests in parallel).
fs::path fresh_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d =
      fs::temp_directory_path() / (std::string("grug_scene_cache_") + info->name() + "_" +
                                   std::to_string(static_cast<long>(getpid())));
  fs::remove_all(d);
  return d;
}

template <typename T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

template <typename T>
bool same_pod(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

void expect_kd_stats_equal(const KdStats& a, const KdStats& b) {
  EXPECT_EQ(a.depth, b.depth);
  EXPECT_EQ(a.inner_nodes, b.inner_nodes);
  EXPECT_EQ(a.leaves, b.leaves);
  EXPECT_EQ(a.empty_leaves, b.empty_leaves);
  EXPECT_EQ(a.references, b.references);
  EXPECT_EQ(a.largest_leaf, b.largest_leaf);
  EXPECT_EQ(a.large_leaves, b.large_leaves);
}

void expect_scene_equal(const CompiledScene& a, const CompiledScene& b) {
  EXPECT_EQ(a.scene.source, b.scene.source);
  EXPECT_TRUE(same_bytes(a.scene.triangles, b.scene.triangles));
  ASSERT_EQ(a.scene.camera.has_value(), b.scene.camera.has_value());
  if (a.scene.camera) {
    EXPECT_TRUE(same_pod(a.scene.camera->position, b.scene.camera->position));
    EXPECT_TRUE(same_pod(a.scene.camera->target, b.scene.camera->target));
    EXPECT_TRUE(same_pod(a.scene.camera->up, b.scene.camera->up));
    EXPECT_TRUE(same_pod(a.scene.camera->yfov_deg, b.scene.camera->yfov_deg));
  }
  EXPECT_TRUE(same_pod(a.norm.center, b.norm.center));
  EXPECT_TRUE(same_pod(a.norm.scale, b.norm.scale));
  EXPECT_TRUE(same_pod(a.norm.margin, b.norm.margin));
  EXPECT_TRUE(same_bytes(a.wald, b.wald));
  EXPECT_TRUE(same_bytes(a.degenerate, b.degenerate));
  EXPECT_TRUE(same_bytes(a.excluded, b.excluded));
  EXPECT_EQ(a.duplicates, b.duplicates);
  EXPECT_TRUE(same_bytes(a.kd.nodes, b.kd.nodes));
  EXPECT_TRUE(same_bytes(a.kd.indices, b.kd.indices));
  EXPECT_EQ(a.kd_root, b.kd_root);
  expect_kd_stats_equal(a.kd_stats, b.kd_stats);
  EXPECT_TRUE(same_pod(a.kd_bounds.lo, b.kd_bounds.lo));
  EXPECT_TRUE(same_pod(a.kd_bounds.hi, b.kd_bounds.hi));
  EXPECT_TRUE(same_pod(a.kd_seconds, b.kd_seconds));
  EXPECT_TRUE(same_pod(a.kd_cpu_seconds, b.kd_cpu_seconds));
}

void expect_grug_equal(const GrugStructure& a, const GrugStructure& b) {
  EXPECT_EQ(a.grid, b.grid);
  EXPECT_EQ(a.grid_log2, b.grid_log2);
  EXPECT_EQ(a.entry_bytes, b.entry_bytes);
  EXPECT_EQ(a.cell_order, b.cell_order);
  EXPECT_TRUE(same_bytes(a.groups, b.groups));
  EXPECT_TRUE(same_bytes(a.subtrees.nodes, b.subtrees.nodes));
  EXPECT_TRUE(same_bytes(a.subtrees.indices, b.subtrees.indices));
  ASSERT_TRUE(a.hash && b.hash);
  EXPECT_TRUE(same_bytes(*a.hash, *b.hash));
  EXPECT_EQ(a.top_depth, b.top_depth);
  expect_kd_stats_equal(a.subtree_stats, b.subtree_stats);
  EXPECT_EQ(a.empty_groups, b.empty_groups);
}

/// A compiled random scene of 4,000 triangles with a camera, a degenerate triangle and a
/// duplicate (so that every per-triangle array has something in it), and its GrUG structure.
struct Fixture {
  CompiledScene cs;
  GrugStructure grug;
  GrugParams gp;
  Fixture() {
    Scene s;
    s.source = "random.glb";
    s.triangles = scene_test::random_triangles(4000, 0.05f, 7);
    s.triangles.push_back(s.triangles[10]);                                     // a duplicate
    s.triangles.push_back({glm::vec3(0.1f), glm::vec3(0.1f), glm::vec3(0.2f)}); // degenerate
    s.camera = CameraSpec{glm::vec3(0.5f, 1.5f, 3.0f), glm::vec3(0.0f), glm::vec3(0, 1, 0), 40.0f,
                          std::nullopt};
    cs = SceneCompiler::compile(std::move(s));
    cs.kd_seconds = 0.125; // any value: it comes back as stored
    cs.kd_cpu_seconds = 0.0625;
    gp.grid = 32;
    gp.cell_order = grug::CellOrder::MORTON;
    grug = GrugBuilder::build(cs.scene.triangles, cs.excluded, gp);
  }
};

const SceneCacheKey KEY{0x0123456789abcdefull, 0xfedcba9876543210ull};

} // namespace

TEST(SceneCache, Xxh64MatchesTheReference) {
  EXPECT_EQ(xxh64("", 0, 0), 0xEF46DB3751D8E999ull);
  EXPECT_EQ(xxh64("abc", 3, 0), 0x44BC2CF5AD770999ull);
  // 771 bytes (the 32-byte stripes and every tail): the low 32 bits, as zstd's frame checksum.
  std::vector<uint8_t> v;
  for (int r = 0; r < 3; ++r)
    for (int i = 0; i < 256; ++i)
      v.push_back(static_cast<uint8_t>(i));
  v.insert(v.end(), {'a', 'b', 'c'});
  EXPECT_EQ(xxh64(v.data(), v.size(), 0) & 0xffffffffu, 0x6a2cbcb1u);
}

TEST(SceneCache, StoresAndLoadsEveryFieldBitForBit) {
  const Fixture f;
  ASSERT_EQ(f.cs.duplicates, 1u);
  const fs::path dir = fresh_dir() / "made" / "if missing";
  const SceneCache cache(dir.string());
  ASSERT_TRUE(cache.ok());
  EXPECT_FALSE(cache.load(KEY, true)); // nothing yet: a miss
  ASSERT_TRUE(cache.store(KEY, f.cs, &f.grug));
  EXPECT_EQ(fs::path(cache.path(KEY)).parent_path(), dir);
  const auto got = cache.load(KEY, true);
  ASSERT_TRUE(got);
  expect_scene_equal(f.cs, got->cs);
  ASSERT_TRUE(got->grug);
  expect_grug_equal(f.grug, *got->grug);

  // A kd-only entry, and a scene without a camera.
  CompiledScene no_camera = f.cs;
  no_camera.scene.camera.reset();
  const SceneCacheKey kd_key{1, 2};
  ASSERT_TRUE(cache.store(kd_key, no_camera, nullptr));
  const auto kd = cache.load(kd_key, false);
  ASSERT_TRUE(kd);
  expect_scene_equal(no_camera, kd->cs);
  EXPECT_FALSE(kd->grug);
  // Asked for with the other kind: foreign, a miss.
  EXPECT_FALSE(cache.load(kd_key, true));
  fs::remove_all(dir.parent_path().parent_path());
}

// Entries hold GrUG structures with kd subtrees only: one with BVH subtrees is neither keyed nor
// stored, so it is never read back as a kd structure.
TEST(SceneCache, GrugStructuresWithBvhSubtreesAreNotCached) {
  const Fixture f;
  GrugParams gp = f.gp;
  gp.subtree = SubtreeKind::BVH;
  const std::string teapot = std::string(GRUG_SOURCE_DIR) + "/scenes/utah_teapot.glb";
  EXPECT_THROW(SceneCache::key(teapot, KdBuildParams{}, &gp), SceneError);
  const GrugStructure bvh = GrugBuilder::build(f.cs.scene.triangles, f.cs.excluded, gp);
  const fs::path dir = fresh_dir();
  const SceneCache cache(dir.string());
  ASSERT_TRUE(cache.ok());
  EXPECT_FALSE(cache.store(KEY, f.cs, &bvh));
  EXPECT_FALSE(cache.load(KEY, true));
  EXPECT_TRUE(fs::is_empty(dir)) << "no entry and no temporary file";
  fs::remove_all(dir);
}

TEST(SceneCache, KeyFollowsEveryInputButNotThePath) {
  const fs::path dir = fresh_dir();
  fs::create_directories(dir);
  const std::string teapot = std::string(GRUG_SOURCE_DIR) + "/scenes/utah_teapot.glb";
  const fs::path copy = dir / "copy.glb";
  fs::copy_file(teapot, copy);
  GrugParams gp;
  gp.grid = 128;
  const KdBuildParams kd;
  const SceneCacheKey base = SceneCache::key(teapot, kd, &gp);
  EXPECT_EQ(SceneCache::key(teapot, kd, &gp), base);
  EXPECT_EQ(SceneCache::key(copy.string(), kd, &gp), base);
  EXPECT_FALSE(SceneCache::key(teapot, kd, nullptr) == base);
  GrugParams other = gp;
  other.grid = 256;
  EXPECT_FALSE(SceneCache::key(teapot, kd, &other) == base);
  other = gp;
  other.cell_order = grug::CellOrder::MORTON;
  EXPECT_FALSE(SceneCache::key(teapot, kd, &other) == base);
  KdBuildParams kd2;
  kd2.max_depth = 12;
  EXPECT_FALSE(SceneCache::key(teapot, kd2, &gp) == base);
  kd2 = kd;
  kd2.empty_bonus = 0.7f;
  EXPECT_FALSE(SceneCache::key(teapot, kd2, &gp) == base);
  // One byte of the file changed.
  {
    std::fstream fstr(copy, std::ios::in | std::ios::out | std::ios::binary);
    fstr.seekp(100);
    fstr.put('\x5a');
  }
  EXPECT_FALSE(SceneCache::key(copy.string(), kd, &gp) == base);
  EXPECT_THROW(SceneCache::key((dir / "missing.glb").string(), kd, &gp), std::exception);
  fs::remove_all(dir);
}

TEST(SceneCache, TruncatedCorruptAndForeignEntriesAreMisses) {
  const Fixture f;
  const fs::path dir = fresh_dir();
  const SceneCache cache(dir.string());
  ASSERT_TRUE(cache.store(KEY, f.cs, &f.grug));
  const std::string file = cache.path(KEY);
  std::vector<char> good;
  {
    std::ifstream in(file, std::ios::binary);
    good.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_GT(good.size(), 1000u);
  const auto write = [&](const std::vector<char>& bytes) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  };
  // Truncated anywhere: in the header, in a field header, in a field, one byte short.
  for (size_t size : {size_t{0}, size_t{5}, size_t{20}, size_t{40}, size_t{47}, good.size() / 2,
                      good.size() - 1}) {
    write(std::vector<char>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(size)));
    EXPECT_FALSE(cache.load(KEY, true)) << "truncated to " << size;
  }
  // One byte too many.
  std::vector<char> longer = good;
  longer.push_back(0);
  write(longer);
  EXPECT_FALSE(cache.load(KEY, true));
  // A flipped bit in the header, a field's size, and the data of the hash table.
  for (size_t at : {size_t{9}, size_t{32}, size_t{40}, good.size() / 2, good.size() - 10}) {
    std::vector<char> bad = good;
    bad[at] ^= 0x10;
    write(bad);
    EXPECT_FALSE(cache.load(KEY, true)) << "bit flipped at " << at;
  }
  // Garbage of the same size.
  std::vector<char> garbage(good.size());
  for (size_t i = 0; i < garbage.size(); ++i)
    garbage[i] = static_cast<char>((i * 2654435761u) >> 13);
  write(garbage);
  EXPECT_FALSE(cache.load(KEY, true));
  // A huge claimed field size does not allocate.
  std::vector<char> huge = good;
  const uint64_t big = uint64_t{1} << 62;
  std::memcpy(huge.data() + 32, &big, sizeof big);
  write(huge);
  EXPECT_FALSE(cache.load(KEY, true));
  // Another key's entry under this key's name: foreign.
  write(good);
  const SceneCacheKey other{KEY.lo + 1, KEY.hi};
  fs::copy_file(file, cache.path(other));
  EXPECT_FALSE(cache.load(other, true));
  // A folder where the entry should be.
  const SceneCacheKey dir_key{5, 6};
  fs::create_directories(cache.path(dir_key));
  EXPECT_FALSE(cache.load(dir_key, true));
  EXPECT_FALSE(cache.store(dir_key, f.cs, &f.grug));
  // The good one still loads, and storing over a bad one repairs it.
  ASSERT_TRUE(cache.load(KEY, true));
  write(garbage);
  ASSERT_TRUE(cache.store(KEY, f.cs, &f.grug));
  const auto repaired = cache.load(KEY, true);
  ASSERT_TRUE(repaired);
  expect_grug_equal(f.grug, *repaired->grug);
  // No temporary file is left behind.
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  fs::remove_all(dir);
}

TEST(SceneCache, AFolderThatCannotBeMadeIsNoCache) {
  const fs::path dir = fresh_dir();
  fs::create_directories(dir);
  { std::ofstream(dir / "a file") << "x"; }
  const SceneCache under_file((dir / "a file" / "cache").string());
  EXPECT_FALSE(under_file.ok());
  const SceneCache file_itself((dir / "a file").string());
  EXPECT_FALSE(file_itself.ok());
  const Fixture f;
  EXPECT_FALSE(file_itself.store(KEY, f.cs, &f.grug));
  EXPECT_FALSE(file_itself.load(KEY, true));
  fs::remove_all(dir);
}

TEST(SceneCache, ConcurrentWritersLeaveAValidEntry) {
  const Fixture f;
  const fs::path dir = fresh_dir();
  const SceneCache cache(dir.string());
  ASSERT_TRUE(cache.ok());
  // Processes: four children store the same key five times each, at once.
  std::vector<pid_t> children;
  for (int c = 0; c < 4; ++c) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      bool ok = true;
      for (int i = 0; i < 5; ++i)
        ok = cache.store(KEY, f.cs, &f.grug) && ok;
      _exit(ok ? 0 : 1);
    }
    children.push_back(pid);
  }
  // Meanwhile this process reads: a miss before the first rename, else a whole entry.
  std::atomic<int> loads{0};
  for (int i = 0; i < 20; ++i)
    if (const auto got = cache.load(KEY, true)) {
      ++loads;
      EXPECT_TRUE(same_bytes(*got->grug->hash, *f.grug.hash));
    }
  for (pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  // Threads: the same, in one process.
  std::vector<std::thread> threads;
  std::atomic<int> failed{0};
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 3; ++i) {
        if (!cache.store(KEY, f.cs, &f.grug))
          ++failed;
        const auto got = cache.load(KEY, true);
        if (!got || !same_bytes(got->cs.kd.nodes, f.cs.kd.nodes))
          ++failed;
      }
    });
  for (auto& t : threads)
    t.join();
  EXPECT_EQ(failed.load(), 0);
  const auto got = cache.load(KEY, true);
  ASSERT_TRUE(got);
  expect_scene_equal(f.cs, got->cs);
  expect_grug_equal(f.grug, *got->grug);
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  }
  EXPECT_EQ(files, 1u);
  fs::remove_all(dir);
}
