#include "scenes/bvh_builder.h"

#include "scenes/scene_error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace scene {

namespace {

/// `a` grows to hold `b` (an empty `b`, lo = +inf and hi = -inf, changes nothing).
__attribute__((always_inline)) inline void grow(Aabb& a, const Aabb& b) {
  for (int k = 0; k < 3; ++k) {
    a.lo[k] = std::min(a.lo[k], b.lo[k]);
    a.hi[k] = std::max(a.hi[k], b.hi[k]);
  }
}

} // namespace

void BvhStats::merge(const BvhStats& o) {
  depth = std::max(depth, o.depth);
  nodes += o.nodes;
  inner_nodes += o.inner_nodes;
  leaves += o.leaves;
  empty_leaves += o.empty_leaves;
  references += o.references;
  largest_leaf = std::max(largest_leaf, o.largest_leaf);
}

BvhBuilder::BvhBuilder(const std::vector<Triangle>& tris, BvhBuildParams params)
    : m_tris(tris), m_params(params) {
  const BvhBuildParams& p = m_params;
  if (p.bins < 2 || p.bins > 256)
    throw SceneError(fmt::format("BVH: {} bins per axis; must be 2 to 256", p.bins));
  if (p.max_depth < 0 || p.max_depth > MAX_DEPTH)
    throw SceneError(fmt::format("BVH: maximum depth {}; must be 0 to {} (the traversal stack)",
                                 p.max_depth, MAX_DEPTH));
  if (p.leaf_size < 1 || p.max_leaf_size < p.leaf_size || p.max_leaf_size > GRUG_BVH_MAX_COUNT)
    throw SceneError(fmt::format("BVH: leaf sizes {} and {}; need 1 <= leaf_size <= "
                                 "max_leaf_size <= {}",
                                 p.leaf_size, p.max_leaf_size, GRUG_BVH_MAX_COUNT));
  if (!(p.traversal_cost >= 0.0f) || !(p.intersect_cost > 0.0f) ||
      !std::isfinite(p.traversal_cost) || !std::isfinite(p.intersect_cost))
    throw SceneError(fmt::format("BVH: costs K_T {} and K_I {}; need K_T >= 0 and K_I > 0, finite",
                                 p.traversal_cost, p.intersect_cost));
  m_bins.resize(size_t{3} * p.bins);
  m_used.resize(size_t{3} * p.bins);
  m_right.resize(p.bins);
}

uint32_t BvhBuilder::build(const std::vector<TriRef>& refs, BvhArrays& out, BvhStats& stats) {
  if (out.nodes.size() >= std::numeric_limits<uint32_t>::max() - 2 * refs.size() - 1)
    throw SceneError("BVH: more nodes than a 32-bit child index can address");
  m_refs.clear();
  m_refs.reserve(refs.size());
  Aabb all, centres;
  for (const TriRef& r : refs) {
    m_refs.push_back({r.box, (r.box.lo + r.box.hi) * 0.5f, r.id, {0, 0, 0}});
    grow(all, r.box);
    centres.extend(m_refs.back().centre);
  }
  const double area = all.area();
  m_inv_root_area = area > 0.0 ? 1.0 / area : 0.0;
  const uint32_t root = static_cast<uint32_t>(out.nodes.size());
  out.nodes.push_back({});
  BvhStats tree;
  if (m_refs.empty()) {
    out.nodes[root] = GrugBvhNode{{0.0f, 0.0f, 0.0f},
                                  {0.0f, 0.0f, 0.0f},
                                  static_cast<uint32_t>(out.indices.size()),
                                  GRUG_BVH_LEAF};
    tree.nodes = tree.leaves = tree.empty_leaves = 1;
  } else {
    node(root, 0, m_refs.size(), 0, all, centres, out, tree);
  }
  const double sah = tree.sah_cost;
  stats.merge(tree);
  stats.sah_cost = sah;
  return root;
}

uint32_t BvhBuilder::build_all(const std::vector<uint8_t>& excluded, BvhArrays& out,
                               BvhStats& stats, Aabb* bounds) {
  std::vector<TriRef> refs;
  refs.reserve(m_tris.size());
  Aabb all;
  for (size_t i = 0; i < m_tris.size(); ++i) {
    if (!excluded.empty() && excluded[i])
      continue;
    TriRef r{static_cast<uint32_t>(i), {}};
    for (const glm::vec3& v : m_tris[i])
      r.box.extend(v);
    grow(all, r.box);
    refs.push_back(r);
  }
  if (refs.empty())
    all = Aabb{glm::vec3(0.0f), glm::vec3(0.0f)};
  if (bounds)
    *bounds = all;
  return build(refs, out, stats);
}

BvhBuilder::Split BvhBuilder::find_split(size_t begin, size_t end, const Aabb& box,
                                         const Aabb& centres) {
  Split best{std::numeric_limits<double>::infinity(), -1, 0, {}, {}};
  const double area = box.area();
  const double inv_area = area > 0.0 ? 1.0 / area : 0.0;
  const double kt = m_params.traversal_cost, ki = m_params.intersect_cost;
  const uint32_t nb = m_params.bins;
  const size_t n = end - begin;
  // Step 1: every reference's bin on each axis with centroid extent (bin of centroid c:
  // floor((c - lo) * B / extent) in double, the last bin holding c = hi), one pass.
  bool binned[3];
  double lo[3], scale[3];
  for (int k = 0; k < 3; ++k) {
    const float extent = centres.hi[k] - centres.lo[k];
    binned[k] = extent > 0.0f;
    lo[k] = centres.lo[k];
    scale[k] = binned[k] ? static_cast<double>(nb) / static_cast<double>(extent) : 0.0;
  }
  if (!binned[0] && !binned[1] && !binned[2])
    return best;
  // m_bins is all empty here; the bins this node fills are listed per axis in m_used.
  uint32_t used[3] = {0, 0, 0};
  const double last = static_cast<double>(nb - 1);
  for (size_t i = begin; i < end; ++i) {
    Ref& r = m_refs[i];
    for (int k = 0; k < 3; ++k) {
      const double f = (static_cast<double>(r.centre[k]) - lo[k]) * scale[k];
      const uint32_t b = f >= last ? nb - 1 : static_cast<uint32_t>(f);
      r.bin[k] = static_cast<uint8_t>(b);
      Bin& bin = m_bins[k * nb + b];
      if (bin.count++ == 0)
        m_used[k * nb + used[k]++] = static_cast<uint8_t>(b);
      grow(bin.box, r.box);
    }
  }
  // Step 2: per axis, the boundaries after each non-empty bin (crossing an empty bin changes
  // neither side, so the cost is that of the boundary before it, which wins a tie): the boxes
  // of the bins from each on, then one sweep from the left; the first cheapest (axis, boundary)
  // wins. Then the bins are emptied again.
  for (int k = 0; k < 3; ++k) {
    Bin* bins = &m_bins[k * nb];
    uint8_t* list = &m_used[k * nb];
    const uint32_t m = used[k];
    if (!binned[k]) { // every reference in bin 0
      bins[0] = Bin{};
      continue;
    }
    std::sort(list, list + m);
    m_right[m - 1] = bins[list[m - 1]].box;
    for (uint32_t j = m - 1; j-- > 1;) {
      m_right[j] = bins[list[j]].box;
      grow(m_right[j], m_right[j + 1]);
    }
    Aabb left;
    size_t nl = 0;
    for (uint32_t j = 0; j + 1 < m; ++j) {
      const Bin& b = bins[list[j]];
      grow(left, b.box);
      nl += b.count;
      const size_t nr = n - nl;
      const double cost =
          kt + ki *
                   (static_cast<double>(left.area()) * static_cast<double>(nl) +
                    static_cast<double>(m_right[j + 1].area()) * static_cast<double>(nr)) *
                   inv_area;
      if (cost < best.cost)
        best = {cost, k, list[j], left, m_right[j + 1]};
    }
    for (uint32_t j = 0; j < m; ++j)
      bins[list[j]] = Bin{};
  }
  return best;
}

void BvhBuilder::leaf(uint32_t index, size_t begin, size_t end, int depth, double area,
                      BvhArrays& out, BvhStats& stats) {
  const size_t count = end - begin;
  if (count > GRUG_BVH_MAX_COUNT)
    throw SceneError(fmt::format("BVH: leaf of {} triangles is too large", count));
  const size_t first = out.indices.size();
  if (first + count > std::numeric_limits<uint32_t>::max())
    throw SceneError("BVH: more triangle references than a 32-bit offset can address");
  for (size_t i = begin; i < end; ++i)
    out.indices.push_back(m_refs[i].id);
  std::sort(out.indices.begin() + static_cast<std::ptrdiff_t>(first), out.indices.end());
  out.nodes[index].data = static_cast<uint32_t>(first);
  out.nodes[index].info = GRUG_BVH_LEAF | (static_cast<uint32_t>(count) << GRUG_BVH_SHIFT);
  stats.depth = std::max(stats.depth, static_cast<uint32_t>(depth));
  ++stats.nodes;
  ++stats.leaves;
  stats.empty_leaves += count == 0;
  stats.references += count;
  stats.largest_leaf = std::max(stats.largest_leaf, static_cast<uint32_t>(count));
  stats.sah_cost += static_cast<double>(m_params.intersect_cost) * static_cast<double>(count) *
                    area * m_inv_root_area;
}

void BvhBuilder::node(uint32_t index, size_t begin, size_t end, int depth, const Aabb& box,
                      const Aabb& centres, BvhArrays& out, BvhStats& stats) {
  for (int k = 0; k < 3; ++k) {
    out.nodes[index].lo[k] = box.lo[k];
    out.nodes[index].hi[k] = box.hi[k];
  }
  const size_t n = end - begin;
  const double area = box.area();
  if (n <= m_params.leaf_size || depth >= m_params.max_depth) {
    leaf(index, begin, end, depth, area, out, stats);
    return;
  }

  // Step 1: the cheapest binned split, a leaf when the SAH prefers one (and the node is small
  // enough), or -- all centroids in one point -- halves in the references' order.
  const Split split = find_split(begin, end, box, centres);
  size_t mid;
  int axis = split.axis;
  Aabb lbox, rbox, lcentres, rcentres;
  if (split.axis < 0) {
    if (n <= m_params.max_leaf_size) {
      leaf(index, begin, end, depth, area, out, stats);
      return;
    }
    mid = begin + n / 2;
    axis = 0;
    for (size_t i = begin; i < end; ++i)
      grow(i < mid ? lbox : rbox, m_refs[i].box);
    lcentres = rcentres = centres;
  } else {
    if (split.cost >= static_cast<double>(m_params.intersect_cost) * static_cast<double>(n) &&
        n <= m_params.max_leaf_size) {
      leaf(index, begin, end, depth, area, out, stats);
      return;
    }
    // Step 2: partition by the split axis' bin (left: bins 0..split.bin), gathering each side's
    // centroid bounds; the boxes are the bins'.
    const int k = split.axis;
    const auto left = [&](const Ref& r) { return r.bin[k] <= split.bin; };
    size_t i = begin, j = end;
    for (;;) {
      while (i < j && left(m_refs[i]))
        lcentres.extend(m_refs[i++].centre);
      while (i < j && !left(m_refs[j - 1]))
        rcentres.extend(m_refs[--j].centre);
      if (i >= j)
        break;
      std::swap(m_refs[i], m_refs[j - 1]);
    }
    mid = i;
    lbox = split.left;
    rbox = split.right;
  }

  // Step 3: children adjacent, then each subtree depth first.
  const uint32_t child = static_cast<uint32_t>(out.nodes.size());
  out.nodes.push_back({});
  out.nodes.push_back({});
  out.nodes[index].data = child;
  out.nodes[index].info = static_cast<uint32_t>(axis);
  ++stats.nodes;
  ++stats.inner_nodes;
  stats.sah_cost += static_cast<double>(m_params.traversal_cost) * area * m_inv_root_area;
  node(child, begin, mid, depth + 1, lbox, lcentres, out, stats);
  node(child + 1, mid, end, depth + 1, rbox, rcentres, out, stats);
}

} // namespace scene
