/// kd-tree SAH builder, GrUG builder (cell coverage, hash layout) and memory image.

#include "scenes/grug_builder.h"
#include "scenes/kd_builder.h"
#include "scenes/scene_compiler.h"
#include "scenes/scene_error.h"
#include "scenes/wald_triangle.h"
#include "tests/scene/random_scene.h"

#include <gtest/gtest.h>

#include <cstring>
#include <functional>

using namespace scene;

namespace {

float split_of(const GrugKdNode& n) {
  float f;
  std::memcpy(&f, &n.data, 4);
  return f;
}

/// Visits every leaf with its box; checks children indices on the way.
void walk(const KdArrays& a, uint32_t node, const Aabb& box, int depth,
          const std::function<void(const GrugKdNode&, const Aabb&, int)>& leaf) {
  ASSERT_LT(node, a.nodes.size());
  const GrugKdNode& n = a.nodes[node];
  const uint32_t axis = n.info & GRUG_KD_AXIS_MASK;
  if (axis == GRUG_KD_LEAF) {
    leaf(n, box, depth);
    return;
  }
  const float s = split_of(n);
  ASSERT_GT(s, box.lo[axis]);
  ASSERT_LT(s, box.hi[axis]);
  Aabb l = box, r = box;
  l.hi[axis] = s;
  r.lo[axis] = s;
  walk(a, n.info >> GRUG_KD_SHIFT, l, depth + 1, leaf);
  walk(a, (n.info >> GRUG_KD_SHIFT) + 1, r, depth + 1, leaf);
}

bool overlaps(const Triangle& t, const Aabb& b) {
  Aabb tb;
  for (const auto& v : t)
    tb.extend(v);
  return !tb.intersection(b).empty();
}

} // namespace

TEST(KdBuilder, ClipGivesTheExactBoxOfTheClippedTriangle) {
  const Triangle t{glm::vec3(-1, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 2, 0)};
  const Aabb box{glm::vec3(0.5f, -1, -1), glm::vec3(2, 2, 1)};
  const Aabb r = KdBuilder::clip(t, box, Aabb{});
  EXPECT_FLOAT_EQ(r.lo.x, 0.5f);
  EXPECT_FLOAT_EQ(r.hi.x, 1.0f);
  EXPECT_FLOAT_EQ(r.lo.y, 0.0f);
  EXPECT_FLOAT_EQ(r.hi.y, 1.0f); // the edge (1,0)-(0,2) at x = 0.5 is at y = 1
}

TEST(KdBuilder, EveryTriangleReachesEveryLeafItOverlapsAndDepthIsBounded) {
  const auto tris = scene_test::random_triangles(3000, 0.05f, 7);
  KdBuilder b(tris);
  KdArrays a;
  KdStats st;
  Aabb bounds;
  const uint32_t root = b.build_all({}, a, st, &bounds);
  EXPECT_LE(st.depth, static_cast<uint32_t>(KdBuilder::auto_depth(tris.size())));
  EXPECT_EQ(st.inner_nodes + st.leaves, a.nodes.size());
  std::vector<uint32_t> seen(tris.size(), 0);
  uint64_t refs = 0;
  walk(a, root, bounds, 0, [&](const GrugKdNode& n, const Aabb& box, int) {
    const uint32_t count = n.info >> GRUG_KD_SHIFT;
    refs += count;
    for (uint32_t i = 0; i < count; ++i) {
      const uint32_t id = a.indices[n.data + i];
      ++seen[id];
      EXPECT_TRUE(overlaps(tris[id], box)) << "triangle " << id << " in a leaf it does not touch";
    }
  });
  EXPECT_EQ(refs, st.references);
  for (size_t i = 0; i < tris.size(); ++i)
    EXPECT_GE(seen[i], 1u) << "triangle " << i << " in no leaf";
  // SAH sanity: far fewer references per leaf than a flat list, and a real tree.
  EXPECT_GT(st.depth, 10u);
  EXPECT_LT(static_cast<double>(st.references) / static_cast<double>(st.leaves), 8.0);
}

TEST(KdBuilder, FirstSplitSeparatesTwoClusters) {
  auto left = scene_test::random_triangles(200, 0.01f, 1);
  auto right = scene_test::random_triangles(200, 0.01f, 2);
  for (auto& t : left)
    for (auto& v : t)
      v = glm::vec3(-0.9f) + 0.05f * (v + glm::vec3(1.0f)); // inside [-0.898, -0.802]^3
  for (auto& t : right)
    for (auto& v : t)
      v = glm::vec3(0.8f) + 0.05f * (v + glm::vec3(1.0f)); // inside [0.802, 0.898]^3
  left.insert(left.end(), right.begin(), right.end());
  KdBuilder b(left);
  KdArrays a;
  KdStats st;
  const uint32_t root = b.build_all({}, a, st);
  ASSERT_NE(a.nodes[root].info & GRUG_KD_AXIS_MASK, GRUG_KD_LEAF);
  const float s = split_of(a.nodes[root]);
  EXPECT_GT(s, -0.81f); // the clusters end before -0.81 and begin after 0.79
  EXPECT_LT(s, 0.79f);
}

TEST(KdBuilder, SmallNodeIsALeaf) {
  const std::vector<Triangle> tris{{glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)}};
  KdBuilder b(tris);
  KdArrays a;
  KdStats st;
  const uint32_t root = b.build_all({}, a, st);
  EXPECT_EQ(a.nodes[root].info, GRUG_KD_LEAF | (1u << GRUG_KD_SHIFT));
  EXPECT_EQ(st.depth, 0u);
}

TEST(KdBuilder, ReportsTheLeavesItCouldNotSplit) {
  // 2000 coincident triangles and 100 separate ones: no plane separates the 2000, so they end
  // in one leaf, which the stats name (grugsim scene and run warn about it).
  std::vector<Triangle> tris(2000,
                             Triangle{glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)});
  for (int i = 0; i < 100; ++i) {
    const float x = 2.0f + static_cast<float>(i);
    tris.push_back({glm::vec3(x, 0, 0), glm::vec3(x + 0.5f, 0, 0), glm::vec3(x, 0.5f, 0)});
  }
  KdBuilder b(tris);
  KdArrays a;
  KdStats st;
  b.build_all({}, a, st);
  EXPECT_EQ(st.largest_leaf, 2000u);
  EXPECT_EQ(st.large_leaves, 1u);
  EXPECT_GT(st.leaves, 1u);
}

class GrugCoverage : public ::testing::TestWithParam<std::tuple<uint32_t, uint32_t>> {};

TEST_P(GrugCoverage, EveryCellBelongsToExactlyOneGroup) {
  const auto [grid, seed] = GetParam();
  const auto tris = scene_test::random_triangles(1500, 0.04f, seed);
  GrugParams p;
  p.grid = grid;
  const GrugStructure g = GrugBuilder::build(tris, {}, p);
  ASSERT_GT(g.groups.size(), 1u);
  const float h = 2.0f / static_cast<float>(grid);
  std::vector<uint8_t> count(size_t{grid} * grid * grid, 0);
  for (size_t gi = 0; gi < g.groups.size(); ++gi) {
    const GrugGroup& gr = g.groups[gi];
    uint32_t lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      const float a = (gr.lo[k] + 1.0f) / h, b = (gr.hi[k] + 1.0f) / h;
      ASSERT_EQ(a, std::floor(a)) << "group " << gi << " box not cell-aligned";
      ASSERT_EQ(b, std::floor(b));
      ASSERT_LT(a, b);
      lo[k] = static_cast<uint32_t>(a);
      hi[k] = static_cast<uint32_t>(b);
    }
    for (uint32_t x = lo[0]; x < hi[0]; ++x)
      for (uint32_t y = lo[1]; y < hi[1]; ++y)
        for (uint32_t z = lo[2]; z < hi[2]; ++z) {
          const uint64_t cell = g.cell_id(x, y, z);
          ++count[cell];
          ASSERT_EQ(g.entry(cell), gi) << "hash entry of cell " << cell;
        }
  }
  for (size_t c = 0; c < count.size(); ++c)
    ASSERT_EQ(count[c], 1) << "cell " << c << (count[c] ? " overlapped" : " not covered");
}

INSTANTIATE_TEST_SUITE_P(RandomScenes, GrugCoverage,
                         ::testing::Values(std::make_tuple(16u, 1u), std::make_tuple(32u, 2u),
                                           std::make_tuple(64u, 3u), std::make_tuple(128u, 4u)));

TEST(GrugBuilder, CellIdIsXMajorConcatenation) {
  GrugStructure g;
  g.grid = 512;
  g.grid_log2 = 9;
  EXPECT_EQ(g.cell_id(1, 0, 0), 1u << 18);
  EXPECT_EQ(g.cell_id(0, 1, 0), 1u << 9);
  EXPECT_EQ(g.cell_id(3, 5, 7), (3u << 18) | (5u << 9) | 7u);
}

TEST(GrugBuilder, Grid512FourByteTableIsExactly512MiB) {
  const auto tris = scene_test::random_triangles(50, 0.1f, 5);
  GrugParams p;
  p.grid = 512;
  p.entry = HashEntrySize::FOUR;
  const GrugStructure g = GrugBuilder::build(tris, {}, p);
  EXPECT_EQ(g.entry_bytes, 4u);
  EXPECT_EQ(g.hash->size(), uint64_t{512} * 1024 * 1024);
}

TEST(GrugBuilder, TwoByteEntriesWhenTheGroupsFitAndAnErrorWhenNot) {
  const auto tris = scene_test::random_triangles(200, 0.05f, 6);
  GrugParams p;
  p.grid = 64;
  const GrugStructure g = GrugBuilder::build(tris, {}, p);
  EXPECT_EQ(g.entry_bytes, 2u);
  EXPECT_EQ(g.hash->size(), uint64_t{64} * 64 * 64 * 2);
  // 30k tiny scattered triangles give more than 65536 groups at grid 256.
  const auto many = scene_test::random_triangles(30000, 0.002f, 8);
  p.grid = 256;
  p.entry = HashEntrySize::TWO;
  try {
    GrugBuilder::build(many, {}, p);
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("2-byte"), std::string::npos) << e.what();
  }
  p.entry = HashEntrySize::AUTO;
  const GrugStructure big = GrugBuilder::build(many, {}, p);
  EXPECT_GT(big.groups.size(), 65536u);
  EXPECT_EQ(big.entry_bytes, 4u);
}

TEST(GrugBuilder, BadGridIsAnError) {
  GrugParams p;
  p.grid = 300;
  EXPECT_THROW(GrugBuilder::build({}, {}, p), SceneError);
}

TEST(MemoryImage, RegionsFollowTheBootDescriptor) {
  Scene s;
  s.source = "random";
  s.triangles = scene_test::random_triangles(100, 0.1f, 9);
  const CompiledScene cs = SceneCompiler::compile(s);
  GrugParams p;
  p.grid = 32;
  const GrugStructure g = GrugBuilder::build(cs.scene.triangles, cs.degenerate, p);
  const Camera cam(Camera::frame(cs.kd_bounds), 16, 8);
  const MemoryImage img = SceneCompiler::memory_image(cs, g, cam);
  ASSERT_EQ(img.regions().front().name, "boot");
  EXPECT_EQ(img.regions().front().base, 0x90000000u);
  uint64_t end = 0;
  for (const MemoryRegion& r : img.regions()) {
    EXPECT_EQ(r.base % GRUG_REGION_ALIGN, 0u) << r.name;
    EXPECT_GE(r.base, end) << r.name << " overlaps the previous region";
    end = r.base + r.size;
    if (r.data) {
      EXPECT_EQ(r.data->size(), r.size) << r.name;
    }
  }
  GrugBootDescriptor d;
  ASSERT_EQ(img.find("boot")->data->size(), sizeof d);
  std::memcpy(&d, img.find("boot")->data->data(), sizeof d);
  EXPECT_EQ(d.magic, GRUG_BOOT_MAGIC);
  EXPECT_EQ(d.grid_log2, 5u);
  EXPECT_EQ(d.triangle_count, 100u);
  EXPECT_EQ(d.grug_hash.base, img.find("grug_hash")->base);
  EXPECT_EQ(d.grug_hash.size, 32u * 32 * 32 * d.hash_entry_bytes);
  EXPECT_EQ(d.framebuffer.size, 16u * 8 * sizeof(GrugHit));
  EXPECT_EQ(d.triangles.size, 100u * 48);
  EXPECT_EQ(d.group_count, g.groups.size());
  EXPECT_FLOAT_EQ(d.norm_scale, cs.norm.scale);
}

extern "C" unsigned grug_layout_c_size(int which);

TEST(MemoryImage, CAndCppSeeTheSameLayout) {
  EXPECT_EQ(grug_layout_c_size(0), sizeof(GrugKdNode));
  EXPECT_EQ(grug_layout_c_size(1), sizeof(GrugWaldTriangle));
  EXPECT_EQ(grug_layout_c_size(2), sizeof(GrugGroup));
  EXPECT_EQ(grug_layout_c_size(3), sizeof(GrugBootDescriptor));
  EXPECT_EQ(grug_layout_c_size(4), offsetof(GrugBootDescriptor, cam_origin));
  EXPECT_EQ(grug_layout_c_size(5), sizeof(GrugBvhNode));
  EXPECT_EQ(grug_layout_c_size(6), offsetof(GrugBvhNode, data));
}

TEST(MemoryImage, PastTheEndOfMemoryIsAnError) {
  MemoryImage img(0x90000000u, 0x90001000u);
  img.add_zero("a", 0x800);
  EXPECT_THROW(img.add_zero("b", 0x1000), SceneError);
  EXPECT_THROW(img.add_zero("a", 1), SceneError);
}
