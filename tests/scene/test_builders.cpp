/// kd-tree SAH builder, BVH builder, GrUG builder (cell coverage, hash layout, BVH subtrees) and
/// memory image.

#include "scenes/bvh_builder.h"
#include "scenes/grug_builder.h"
#include "scenes/kd_builder.h"
#include "scenes/scene_compiler.h"
#include "scenes/scene_error.h"
#include "scenes/wald_triangle.h"
#include "tests/scene/random_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <set>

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

namespace {

bool contains(const Aabb& outer, const Aabb& inner) {
  for (int k = 0; k < 3; ++k)
    if (inner.lo[k] < outer.lo[k] || inner.hi[k] > outer.hi[k])
      return false;
  return true;
}

Aabb box_of(const GrugBvhNode& n) {
  return Aabb{glm::vec3(n.lo[0], n.lo[1], n.lo[2]), glm::vec3(n.hi[0], n.hi[1], n.hi[2])};
}

Aabb box_of(const Triangle& t) {
  Aabb b;
  for (const auto& v : t)
    b.extend(v);
  return b;
}

/// Walks the BVH at `root` checking its shape: children after their parent and inside the
/// arrays, every node's box inside its parent's, each leaf's ids ascending and their boxes
/// (`tri_box`) inside the leaf's box. Counts each triangle id's references into `seen` and
/// returns the deepest leaf's depth; `nodes` gets the nodes reached.
uint32_t check_bvh(const BvhArrays& a, uint32_t root, const std::function<Aabb(uint32_t)>& tri_box,
                   std::vector<uint32_t>& seen, uint64_t& nodes) {
  uint32_t deepest = 0;
  struct Item {
    uint32_t node;
    uint32_t depth;
  };
  std::vector<Item> todo{{root, 0}};
  while (!todo.empty()) {
    const Item it = todo.back();
    todo.pop_back();
    ++nodes;
    EXPECT_LT(it.node, a.nodes.size());
    if (it.node >= a.nodes.size())
      return deepest;
    const GrugBvhNode& n = a.nodes[it.node];
    const Aabb box = box_of(n);
    EXPECT_FALSE(box.empty()) << "node " << it.node;
    if ((n.info & GRUG_BVH_AXIS_MASK) == GRUG_BVH_LEAF) {
      deepest = std::max(deepest, it.depth);
      const uint32_t count = n.info >> GRUG_BVH_SHIFT;
      EXPECT_LE(size_t{n.data} + count, a.indices.size());
      for (uint32_t i = 0; i < count; ++i) {
        const uint32_t id = a.indices[n.data + i];
        if (i > 0) {
          EXPECT_LT(a.indices[n.data + i - 1], id) << "leaf " << it.node << " not ascending";
        }
        ++seen.at(id);
        EXPECT_TRUE(contains(box, tri_box(id))) << "triangle " << id << " outside leaf " << it.node;
      }
      continue;
    }
    EXPECT_GT(n.data, it.node) << "children before their parent";
    EXPECT_LT(size_t{n.data} + 1, a.nodes.size());
    for (uint32_t c = n.data; c < n.data + 2; ++c) {
      EXPECT_TRUE(contains(box, box_of(a.nodes[c]))) << "child " << c << " outside " << it.node;
      todo.push_back({c, it.depth + 1});
    }
  }
  return deepest;
}

} // namespace

TEST(BvhBuilder, EveryTriangleOnceBoxesNestAndDepthIsBounded) {
  auto tris = scene_test::random_triangles(5000, 0.05f, 17);
  std::vector<uint8_t> excluded(tris.size(), 0);
  for (size_t i = 0; i < tris.size(); i += 7)
    excluded[i] = 1;
  BvhBuilder b(tris);
  BvhArrays a;
  BvhStats st;
  Aabb bounds;
  const uint32_t root = b.build_all(excluded, a, st, &bounds);
  EXPECT_EQ(root, 0u);
  std::vector<uint32_t> seen(tris.size(), 0);
  uint64_t reached = 0;
  const uint32_t depth = check_bvh(
      a, root, [&](uint32_t id) { return box_of(tris[id]); }, seen, reached);
  for (size_t i = 0; i < tris.size(); ++i)
    ASSERT_EQ(seen[i], excluded[i] ? 0u : 1u) << "triangle " << i;
  EXPECT_EQ(reached, a.nodes.size()) << "every node is reached once";
  EXPECT_EQ(st.nodes, a.nodes.size());
  EXPECT_EQ(st.inner_nodes + st.leaves, st.nodes);
  EXPECT_EQ(st.leaves, st.inner_nodes + 1);
  EXPECT_EQ(st.references, a.indices.size());
  EXPECT_EQ(st.references, tris.size() - (tris.size() + 6) / 7);
  EXPECT_EQ(st.depth, depth);
  EXPECT_LE(st.depth, static_cast<uint32_t>(BvhBuildParams{}.max_depth));
  EXPECT_LE(st.largest_leaf, BvhBuildParams{}.max_leaf_size);
  EXPECT_EQ(st.empty_leaves, 0u);
  EXPECT_TRUE(contains(box_of(a.nodes[root]), bounds) && contains(bounds, box_of(a.nodes[root])));
  // SAH sanity: a real tree, small leaves, and a cost far below the flat list's K_I N.
  EXPECT_GT(st.depth, 8u);
  EXPECT_LT(static_cast<double>(st.references) / static_cast<double>(st.leaves), 4.0);
  EXPECT_GT(st.sah_cost, 0.0);
  EXPECT_LT(st.sah_cost, 0.05 * 20.0 * static_cast<double>(st.references));
}

TEST(BvhBuilder, TwoBuildsGiveIdenticalArrays) {
  const auto tris = scene_test::random_triangles(4000, 0.1f, 23);
  BvhArrays a, b;
  BvhStats sa, sb;
  BvhBuilder(tris).build_all({}, a, sa);
  BvhBuilder builder(tris);
  BvhArrays scratch;
  builder.build_all({}, scratch, sb); // a builder used before gives the same tree again
  sb = BvhStats{};
  builder.build_all({}, b, sb);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  EXPECT_EQ(std::memcmp(a.nodes.data(), b.nodes.data(), a.nodes.size() * sizeof(GrugBvhNode)), 0);
  EXPECT_EQ(a.indices, b.indices);
  EXPECT_EQ(sa.sah_cost, sb.sah_cost);
  EXPECT_EQ(sa.depth, sb.depth);
}

TEST(BvhBuilder, DepthLimitAndLeafSizesHold) {
  const auto tris = scene_test::random_triangles(3000, 0.05f, 29);
  BvhBuildParams p;
  p.max_depth = 5;
  BvhBuilder b(tris, p);
  BvhArrays a;
  BvhStats st;
  const uint32_t root = b.build_all({}, a, st);
  EXPECT_EQ(st.depth, 5u);
  EXPECT_GT(st.largest_leaf, p.max_leaf_size) << "the depth limit makes large leaves";
  std::vector<uint32_t> seen(tris.size(), 0);
  uint64_t reached = 0;
  check_bvh(
      a, root, [&](uint32_t id) { return box_of(tris[id]); }, seen, reached);
  for (size_t i = 0; i < tris.size(); ++i)
    ASSERT_EQ(seen[i], 1u) << "triangle " << i;
  // leaf_size = max_leaf_size = 4: every node of more than 4 triangles is split, every node of
  // at most 4 is a leaf.
  p = BvhBuildParams{};
  p.leaf_size = 4;
  p.max_leaf_size = 4;
  BvhArrays c;
  BvhStats sc;
  const uint32_t c_root = BvhBuilder(tris, p).build_all({}, c, sc);
  EXPECT_EQ(sc.largest_leaf, 4u);
  std::function<uint32_t(uint32_t)> under = [&](uint32_t i) -> uint32_t {
    const GrugBvhNode& n = c.nodes[i];
    if ((n.info & GRUG_BVH_AXIS_MASK) == GRUG_BVH_LEAF)
      return n.info >> GRUG_BVH_SHIFT;
    const uint32_t count = under(n.data) + under(n.data + 1);
    EXPECT_GT(count, 4u) << "inner node " << i << " of at most 4 triangles";
    return count;
  };
  EXPECT_EQ(under(c_root), tris.size());
}

TEST(BvhBuilder, CoincidentCentroidsAreSplitInHalves) {
  // 200 different triangles with one box centre (scaled copies of one triangle about it), so
  // binning cannot separate them: halves in their order, down to leaves of at most 16.
  std::vector<Triangle> tris;
  for (int i = 0; i < 200; ++i) {
    const float s = 0.1f + 0.001f * static_cast<float>(i);
    tris.push_back({glm::vec3(-s, -s, 0), glm::vec3(s, -s, 0), glm::vec3(-s, s, 0)});
  }
  BvhBuilder b(tris);
  BvhArrays a;
  BvhStats st;
  const uint32_t root = b.build_all({}, a, st);
  EXPECT_LE(st.largest_leaf, BvhBuildParams{}.max_leaf_size);
  EXPECT_GT(st.leaves, 8u);
  std::vector<uint32_t> seen(tris.size(), 0);
  uint64_t reached = 0;
  check_bvh(
      a, root, [&](uint32_t id) { return box_of(tris[id]); }, seen, reached);
  for (size_t i = 0; i < tris.size(); ++i)
    ASSERT_EQ(seen[i], 1u) << "triangle " << i;
}

TEST(BvhBuilder, FirstSplitSeparatesTwoClusters) {
  auto left = scene_test::random_triangles(200, 0.01f, 1);
  auto right = scene_test::random_triangles(200, 0.01f, 2);
  for (auto& t : left)
    for (auto& v : t)
      v = glm::vec3(-0.9f) + 0.05f * (v + glm::vec3(1.0f));
  for (auto& t : right)
    for (auto& v : t)
      v = glm::vec3(0.8f) + 0.05f * (v + glm::vec3(1.0f));
  left.insert(left.end(), right.begin(), right.end());
  BvhArrays a;
  BvhStats st;
  const uint32_t root = BvhBuilder(left).build_all({}, a, st);
  ASSERT_NE(a.nodes[root].info & GRUG_BVH_AXIS_MASK, GRUG_BVH_LEAF);
  const GrugBvhNode& l = a.nodes[a.nodes[root].data];
  const GrugBvhNode& r = a.nodes[a.nodes[root].data + 1];
  EXPECT_LT(std::min(l.hi[0], r.hi[0]), -0.79f); // one child per cluster
  EXPECT_GT(std::max(l.lo[0], r.lo[0]), 0.79f);
}

TEST(BvhBuilder, NoTriangleIsOneEmptyLeafAndOneIsALeaf) {
  const std::vector<Triangle> one{{glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)}};
  BvhArrays a;
  BvhStats st;
  BvhBuilder b(one);
  EXPECT_EQ(b.build_all({1}, a, st), 0u);
  EXPECT_EQ(a.nodes[0].info, GRUG_BVH_LEAF);
  EXPECT_EQ(st.empty_leaves, 1u);
  EXPECT_EQ(b.build_all({}, a, st), 1u);
  EXPECT_EQ(a.nodes[1].info, GRUG_BVH_LEAF | (1u << GRUG_BVH_SHIFT));
  EXPECT_EQ(a.nodes[1].hi[1], 1.0f);
  EXPECT_EQ(st.depth, 0u);
}

TEST(BvhBuilder, ParametersOutOfRangeAreAnError) {
  const std::vector<Triangle> none;
  for (int bad = 0; bad < 6; ++bad) {
    BvhBuildParams p;
    switch (bad) {
    case 0:
      p.bins = 1;
      break;
    case 1:
      p.bins = 257;
      break;
    case 2:
      p.max_depth = BvhBuilder::MAX_DEPTH + 1;
      break;
    case 3:
      p.leaf_size = 0;
      break;
    case 4:
      p.max_leaf_size = 0;
      break;
    default:
      p.intersect_cost = 0.0f;
      break;
    }
    EXPECT_THROW(BvhBuilder(none, p), SceneError) << "case " << bad;
  }
}

TEST(GrugBuilder, BvhSubtreesHoldEachGroupsKdSubtreeTriangles) {
  const auto tris = scene_test::random_triangles(2000, 0.06f, 31);
  std::vector<uint8_t> excluded(tris.size(), 0);
  excluded[5] = excluded[50] = 1;
  for (uint32_t grid : {16u, 64u}) {
    GrugParams p;
    p.grid = grid;
    const GrugStructure kd = GrugBuilder::build(tris, excluded, p);
    p.subtree = SubtreeKind::BVH;
    const GrugStructure bvh = GrugBuilder::build(tris, excluded, p);
    const GrugStructure again = GrugBuilder::build(tris, excluded, p);
    EXPECT_EQ(bvh.subtree, SubtreeKind::BVH);
    EXPECT_TRUE(bvh.subtrees.nodes.empty());
    EXPECT_EQ(*bvh.hash, *kd.hash) << "the same groups";
    ASSERT_EQ(bvh.groups.size(), kd.groups.size());
    ASSERT_EQ(again.bvh_subtrees.nodes.size(), bvh.bvh_subtrees.nodes.size());
    EXPECT_EQ(std::memcmp(again.bvh_subtrees.nodes.data(), bvh.bvh_subtrees.nodes.data(),
                          bvh.bvh_subtrees.nodes.size() * sizeof(GrugBvhNode)),
              0);
    EXPECT_EQ(again.bvh_subtrees.indices, bvh.bvh_subtrees.indices);
    uint64_t reached = 0;
    for (size_t gi = 0; gi < kd.groups.size(); ++gi) {
      const GrugGroup& gk = kd.groups[gi];
      const GrugGroup& gb = bvh.groups[gi];
      for (int k = 0; k < 3; ++k) {
        ASSERT_EQ(gk.lo[k], gb.lo[k]) << "group " << gi;
        ASSERT_EQ(gk.hi[k], gb.hi[k]) << "group " << gi;
      }
      ASSERT_EQ(gk.tri_count, gb.tri_count);
      const Aabb group{glm::vec3(gb.lo[0], gb.lo[1], gb.lo[2]),
                       glm::vec3(gb.hi[0], gb.hi[1], gb.hi[2])};
      // The kd subtree's triangle set.
      std::set<uint32_t> kd_ids;
      walk(kd.subtrees, gk.root, group, 0, [&](const GrugKdNode& n, const Aabb&, int) {
        for (uint32_t i = 0; i < n.info >> GRUG_KD_SHIFT; ++i)
          kd_ids.insert(kd.subtrees.indices[n.data + i]);
      });
      std::vector<uint32_t> seen(tris.size(), 0);
      const uint32_t depth = check_bvh(
          bvh.bvh_subtrees, gb.root,
          [&](uint32_t id) {
            const Aabb b = box_of(tris[id]).intersection(group);
            return b.empty() ? Aabb{} : b;
          },
          seen, reached);
      EXPECT_LE(depth, bvh.bvh_subtree_stats.depth);
      std::set<uint32_t> bvh_ids;
      for (size_t id = 0; id < seen.size(); ++id) {
        ASSERT_LE(seen[id], 1u) << "group " << gi << ": triangle " << id << " twice";
        if (seen[id])
          bvh_ids.insert(static_cast<uint32_t>(id));
      }
      ASSERT_EQ(bvh_ids, kd_ids) << "group " << gi;
      ASSERT_EQ(bvh_ids.size(), gb.tri_count) << "group " << gi;
      EXPECT_FALSE(bvh_ids.count(5) || bvh_ids.count(50)) << "excluded triangles";
      if (gb.tri_count > 0) {
        EXPECT_TRUE(contains(group, box_of(bvh.bvh_subtrees.nodes[gb.root]))) << "group " << gi;
      }
    }
    EXPECT_EQ(reached, bvh.bvh_subtrees.nodes.size());
    EXPECT_EQ(bvh.bvh_subtree_stats.nodes, bvh.bvh_subtrees.nodes.size());
    EXPECT_EQ(bvh.bvh_subtree_stats.references, bvh.bvh_subtrees.indices.size());
    EXPECT_EQ(bvh.bvh_subtree_stats.empty_leaves, bvh.empty_groups);
    EXPECT_GT(bvh.memory_bytes(), kd.hash->size());
  }
}

// A structure's subtrees go to grug_nodes and grug_indices, BVH nodes for the GrUG-BVH kernel
// only (each kernel reads the kind it was built for); the BVH kernel needs the baseline BVH.
TEST(GrugBuilder, MemoryImageHoldsTheSubtreesOfTheKernelsKind) {
  Scene s;
  s.source = "random";
  s.triangles = scene_test::random_triangles(100, 0.1f, 9);
  CompiledScene cs = SceneCompiler::compile(s);
  GrugParams p;
  p.grid = 32;
  p.subtree = SubtreeKind::BVH;
  const GrugStructure g = GrugBuilder::build(cs.scene.triangles, cs.excluded, p);
  const Camera cam(Camera::frame(cs.kd_bounds), 4, 4);
  EXPECT_THROW(SceneCompiler::memory_image(cs, g, cam, GRUG_RUN_KERNEL_GRUG), SceneError);
  const MemoryImage img = SceneCompiler::memory_image(cs, g, cam, GRUG_RUN_KERNEL_GRUG_BVH);
  EXPECT_EQ(img.find("grug_nodes")->size, g.bvh_subtrees.nodes.size() * sizeof(GrugBvhNode));
  EXPECT_EQ(img.find("grug_indices")->size, g.bvh_subtrees.indices.size() * sizeof(uint32_t));
  EXPECT_EQ(img.find("bvh_nodes")->size, 0u);
  EXPECT_THROW(SceneCompiler::memory_image(cs, g, cam, GRUG_RUN_KERNEL_BVH), SceneError);
  SceneCompiler::build_bvh(cs);
  const MemoryImage b = SceneCompiler::memory_image(cs, GrugStructure{}, cam, GRUG_RUN_KERNEL_BVH);
  EXPECT_EQ(b.find("bvh_nodes")->size, cs.bvh.nodes.size() * sizeof(GrugBvhNode));
  GrugBootDescriptor d{};
  std::memcpy(&d, b.find("boot")->data->data(), sizeof d);
  EXPECT_EQ(d.bvh_nodes.base, b.find("bvh_nodes")->base);
  EXPECT_EQ(d.bvh_root, cs.bvh_root);
  EXPECT_EQ(d.run_kernel, GRUG_RUN_KERNEL_BVH);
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
