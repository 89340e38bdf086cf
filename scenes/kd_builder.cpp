#include "scenes/kd_builder.h"

#include "scenes/scene_error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace scene {

namespace {

enum : uint32_t { END = 0, PLANAR = 1, START = 2 };
enum : uint8_t { BOTH = 0, LEFT = 1, RIGHT = 2 };

uint32_t float_bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

} // namespace

void KdStats::merge(const KdStats& o) {
  depth = std::max(depth, o.depth);
  inner_nodes += o.inner_nodes;
  leaves += o.leaves;
  empty_leaves += o.empty_leaves;
  references += o.references;
  largest_leaf = std::max(largest_leaf, o.largest_leaf);
  large_leaves += o.large_leaves;
}

KdBuilder::KdBuilder(const std::vector<Triangle>& tris, KdBuildParams params)
    : m_tris(tris), m_params(params), m_side(tris.size(), BOTH) {}

int KdBuilder::auto_depth(size_t n) {
  const double d = 8.0 + 1.3 * std::log2(static_cast<double>(std::max<size_t>(n, 1)));
  return std::min(static_cast<int>(std::lround(d)), 60);
}

Aabb KdBuilder::clip(const Triangle& tri, const Aabb& box, const Aabb& fallback) {
  glm::vec3 poly[9], next[9];
  int n = 3;
  poly[0] = tri[0];
  poly[1] = tri[1];
  poly[2] = tri[2];
  for (int plane = 0; plane < 6 && n > 0; ++plane) {
    const int k = plane >> 1;
    const bool upper = plane & 1;
    const float bound = upper ? box.hi[k] : box.lo[k];
    bool all_in = true;
    for (int i = 0; i < n && all_in; ++i)
      all_in = upper ? poly[i][k] <= bound : poly[i][k] >= bound;
    if (all_in)
      continue;
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const glm::vec3& a = poly[i];
      const glm::vec3& b = poly[(i + 1) % n];
      const bool ain = upper ? a[k] <= bound : a[k] >= bound;
      const bool bin = upper ? b[k] <= bound : b[k] >= bound;
      if (ain)
        next[m++] = a;
      if (ain != bin && m < 9) {
        const float s = (bound - a[k]) / (b[k] - a[k]);
        glm::vec3 p = a + (b - a) * s;
        p[k] = bound;
        next[m++] = p;
      }
    }
    n = m;
    std::copy(next, next + n, poly);
  }
  Aabb r;
  for (int i = 0; i < n; ++i)
    r.extend(poly[i]);
  r = r.intersection(box);
  if (n == 0 || r.empty())
    return fallback;
  return r;
}

void KdBuilder::merge_into(Events& dst, Events& extra) {
  if (extra.empty())
    return;
  std::sort(extra.begin(), extra.end());
  // Backward merge in place: no temporary buffer.
  size_t i = dst.size(), j = extra.size();
  dst.resize(i + j);
  size_t w = i + j;
  while (j > 0) {
    if (i > 0 && extra[j - 1] < dst[i - 1])
      dst[--w] = dst[--i];
    else
      dst[--w] = extra[--j];
  }
  extra.clear();
}

void KdBuilder::add_events(EventLists& ev, uint32_t id, const Aabb& b) {
  for (int k = 0; k < 3; ++k) {
    if (b.lo[k] == b.hi[k]) {
      ev[k].push_back({b.lo[k], id, PLANAR});
    } else {
      ev[k].push_back({b.lo[k], id, START});
      ev[k].push_back({b.hi[k], id, END});
    }
  }
}

uint32_t KdBuilder::build(const std::vector<TriRef>& refs, const Aabb& box, KdArrays& out,
                          KdStats& stats) {
  if (out.nodes.size() >= GRUG_KD_MAX_CHILD)
    throw SceneError("kd-tree: node array full");
  m_max_depth = m_params.max_depth >= 0 ? m_params.max_depth : auto_depth(refs.size());
  if (m_pool.size() < static_cast<size_t>(m_max_depth) + 2)
    m_pool.resize(static_cast<size_t>(m_max_depth) + 2);
  const bool pooled = refs.size() <= SMALL_NODE;
  EventLists heap;
  EventLists& ev = pooled ? m_pool[0][0] : heap;
  for (auto& e : ev) {
    e.clear();
    e.reserve(2 * refs.size());
  }
  for (const TriRef& r : refs)
    add_events(ev, r.id, r.box);
  for (auto& e : ev)
    std::sort(e.begin(), e.end());
  const uint32_t root = static_cast<uint32_t>(out.nodes.size());
  out.nodes.push_back({});
  node(root, ev, pooled, refs.size(), box, 0, out, stats);
  return root;
}

uint32_t KdBuilder::build_all(const std::vector<uint8_t>& excluded, KdArrays& out, KdStats& stats,
                              Aabb* bounds) {
  std::vector<TriRef> refs;
  refs.reserve(m_tris.size());
  Aabb all;
  for (size_t i = 0; i < m_tris.size(); ++i) {
    if (!excluded.empty() && excluded[i])
      continue;
    TriRef r{static_cast<uint32_t>(i), {}};
    for (const glm::vec3& v : m_tris[i])
      r.box.extend(v);
    all.extend(r.box.lo);
    all.extend(r.box.hi);
    refs.push_back(r);
  }
  if (refs.empty())
    all = Aabb{glm::vec3(0.0f), glm::vec3(0.0f)};
  if (bounds)
    *bounds = all;
  return build(refs, all, out, stats);
}

void KdBuilder::sweep_axis(const Events& list, int k, size_t n, const Aabb& box, float inv_area,
                           Split& best) const {
  const float kt = m_params.traversal_cost;
  const float ki = m_params.intersect_cost;
  const glm::vec3 e = box.hi - box.lo;
  const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
  const float cross = e[k1] * e[k2];
  const float side = e[k1] + e[k2];
  size_t nl = 0, nr = n;
  for (size_t i = 0; i < list.size();) {
    const float p = list[i].pos;
    size_t pe = 0, pp = 0, ps = 0;
    while (i < list.size() && list[i].pos == p && list[i].type == END) {
      ++pe;
      ++i;
    }
    while (i < list.size() && list[i].pos == p && list[i].type == PLANAR) {
      ++pp;
      ++i;
    }
    while (i < list.size() && list[i].pos == p && list[i].type == START) {
      ++ps;
      ++i;
    }
    nr -= pp + pe;
    if (p > box.lo[k] && p < box.hi[k]) {
      const float al = 2.0f * (cross + (p - box.lo[k]) * side) * inv_area;
      const float ar = 2.0f * (cross + (box.hi[k] - p) * side) * inv_area;
      auto cost = [&](size_t cl, size_t cr) {
        float c = kt + ki * (al * static_cast<float>(cl) + ar * static_cast<float>(cr));
        return (cl == 0 || cr == 0) ? c * m_params.empty_bonus : c;
      };
      const float c_left = cost(nl + pp, nr);
      const float c_right = cost(nl, nr + pp);
      if (c_left < best.cost)
        best = {c_left, k, p, true};
      if (c_right < best.cost)
        best = {c_right, k, p, false};
    }
    nl += ps + pp;
  }
}

KdBuilder::Split KdBuilder::find_split(const EventLists& ev, size_t n, const Aabb& box,
                                       int depth) const {
  Split best{m_params.intersect_cost * static_cast<float>(n), -1, 0.0f, false};
  const float area = box.area();
  if (n > 0 && depth < m_max_depth && area > 0.0f) {
    const float inv_area = 1.0f / area;
    for (int k = 0; k < 3; ++k)
      sweep_axis(ev[k], k, n, box, inv_area, best);
  }
  return best;
}

void KdBuilder::leaf(uint32_t index, EventLists& ev, bool pooled, int depth, KdArrays& out,
                     KdStats& stats) {
  // The triangle ids, one START or PLANAR event each on axis 0.
  const uint32_t first = static_cast<uint32_t>(out.indices.size());
  for (const Event& e : ev[0])
    if (e.type != END)
      out.indices.push_back(e.tri);
  const uint32_t count = static_cast<uint32_t>(out.indices.size()) - first;
  if (count > GRUG_KD_MAX_CHILD)
    throw SceneError(fmt::format("kd-tree: leaf of {} triangles is too large", count));
  out.nodes[index] = {first, GRUG_KD_LEAF | (count << GRUG_KD_SHIFT)};
  stats.depth = std::max(stats.depth, static_cast<uint32_t>(depth));
  ++stats.leaves;
  stats.empty_leaves += count == 0;
  stats.references += count;
  stats.largest_leaf = std::max(stats.largest_leaf, count);
  stats.large_leaves += count > KdStats::LARGE_LEAF;
  if (!pooled)
    for (auto& list : ev)
      Events().swap(list);
}

void KdBuilder::classify(const EventLists& ev, const Split& split) {
  for (const Event& e : ev[0])
    if (e.type != END)
      m_side[e.tri] = BOTH;
  for (const Event& e : ev[split.axis]) {
    if (e.type == END && e.pos <= split.pos)
      m_side[e.tri] = LEFT;
    else if (e.type == START && e.pos >= split.pos)
      m_side[e.tri] = RIGHT;
    else if (e.type == PLANAR) {
      if (e.pos < split.pos || (e.pos == split.pos && split.planar_left))
        m_side[e.tri] = LEFT;
      else
        m_side[e.tri] = RIGHT;
    }
  }
}

void KdBuilder::clip_straddlers(int k, const Aabb& lbox, const Aabb& rbox) {
  for (uint32_t id : m_straddlers) {
    const Triangle& t = m_tris[id];
    Aabb tb;
    for (const glm::vec3& v : t)
      tb.extend(v);
    Aabb lfb = tb.intersection(lbox), rfb = tb.intersection(rbox);
    lfb.hi[k] = std::max(lfb.hi[k], lfb.lo[k]);
    rfb.lo[k] = std::min(rfb.lo[k], rfb.hi[k]);
    add_events(m_extra_left, id, clip(t, lbox, lfb));
    add_events(m_extra_right, id, clip(t, rbox, rfb));
  }
}

void KdBuilder::split_events(EventLists& ev, bool pooled, size_t n, int k, const Aabb& lbox,
                             const Aabb& rbox, EventLists& left, EventLists& right, size_t& nl,
                             size_t& nr) {
  m_straddlers.clear();
  for (const Event& e : ev[0])
    if (e.type != END) {
      const uint8_t s = m_side[e.tri];
      nl += s != RIGHT;
      nr += s != LEFT;
      if (s == BOTH)
        m_straddlers.push_back(e.tri);
    }
  for (int a = 0; a < 3; ++a) {
    left[a].clear();
    right[a].clear();
    left[a].reserve(ev[a].size() * nl / std::max<size_t>(n, 1) + 8);
    right[a].reserve(ev[a].size() * nr / std::max<size_t>(n, 1) + 8);
    for (const Event& e : ev[a]) {
      const uint8_t s = m_side[e.tri];
      if (s == LEFT)
        left[a].push_back(e);
      else if (s == RIGHT)
        right[a].push_back(e);
    }
    if (!pooled)
      Events().swap(ev[a]);
  }
  clip_straddlers(k, lbox, rbox);
  for (int a = 0; a < 3; ++a) {
    merge_into(left[a], m_extra_left[a]);
    merge_into(right[a], m_extra_right[a]);
  }
}

void KdBuilder::node(uint32_t index, EventLists& ev, bool pooled, size_t n, const Aabb& box,
                     int depth, KdArrays& out, KdStats& stats) {
  // Step 1: the best SAH plane over the three sorted event lists, else a leaf.
  const Split split = find_split(ev, n, box, depth);
  if (split.axis < 0) {
    leaf(index, ev, pooled, depth, out, stats);
    return;
  }

  // Step 2: classify (split-preserving): straddlers stay BOTH.
  classify(ev, split);
  const int k = split.axis;
  Aabb lbox = box, rbox = box;
  lbox.hi[k] = split.pos;
  rbox.lo[k] = split.pos;

  // Step 3: split the lists; straddlers get new clipped events, sorted and merged.
  const bool child_pooled = n <= SMALL_NODE;
  EventLists left_heap, right_heap;
  EventLists& left = child_pooled ? m_pool[depth + 1][0] : left_heap;
  EventLists& right = child_pooled ? m_pool[depth + 1][1] : right_heap;
  size_t nl = 0, nr = 0;
  split_events(ev, pooled, n, k, lbox, rbox, left, right, nl, nr);

  // Step 4: children adjacent, below-split first.
  const size_t child = out.nodes.size();
  if (child + 2 > GRUG_KD_MAX_CHILD)
    throw SceneError("kd-tree: more nodes than the 30-bit child index can address");
  out.nodes.push_back({});
  out.nodes.push_back({});
  out.nodes[index] = {float_bits(split.pos),
                      static_cast<uint32_t>(k) | (static_cast<uint32_t>(child) << GRUG_KD_SHIFT)};
  ++stats.inner_nodes;
  node(static_cast<uint32_t>(child), left, child_pooled, nl, lbox, depth + 1, out, stats);
  node(static_cast<uint32_t>(child + 1), right, child_pooled, nr, rbox, depth + 1, out, stats);
}

} // namespace scene
