#include "scenes/grug_builder.h"

#include "scenes/scene_error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

namespace scene {

namespace {

struct CellBox {
  uint32_t lo[3];
  uint32_t hi[3]; // exclusive
};

/// A triangle reference of the constrained tree: its clipped box and, per axis, the first
/// plane at or above box.lo and the last plane at or below box.hi (global plane indices).
struct CellRef {
  uint32_t id;
  Aabb box;
  uint16_t first[3];
  uint16_t last[3];
};

class Constrained {
public:
  Constrained(const std::vector<Triangle>& tris, const GrugParams& p, GrugStructure& out)
      : m_tris(tris), m_p(p), m_out(out), m_sub(tris, p.kd),
        m_h(2.0f / static_cast<float>(p.grid)) {
    if (p.subtree == SubtreeKind::BVH)
      m_bvh.emplace(tris, p.bvh);
  }

  float plane(uint32_t c) const { return -1.0f + static_cast<float>(c) * m_h; } // exact

  Aabb world(const CellBox& c) const {
    Aabb b;
    for (int k = 0; k < 3; ++k) {
      b.lo[k] = plane(c.lo[k]);
      b.hi[k] = plane(c.hi[k]);
    }
    return b;
  }

  /// Smallest plane index c in [lo, hi] with plane(c) >= x.
  uint32_t first_plane_at_or_above(float x, uint32_t lo, uint32_t hi) const {
    double g = std::ceil((static_cast<double>(x) + 1.0) / static_cast<double>(m_h));
    uint32_t c =
        static_cast<uint32_t>(std::clamp(g, static_cast<double>(lo), static_cast<double>(hi)));
    while (c > lo && plane(c - 1) >= x)
      --c;
    while (c < hi && plane(c) < x)
      ++c;
    return c;
  }
  /// Largest plane index c in [lo, hi] with plane(c) <= x.
  uint32_t last_plane_at_or_below(float x, uint32_t lo, uint32_t hi) const {
    double g = std::floor((static_cast<double>(x) + 1.0) / static_cast<double>(m_h));
    uint32_t c =
        static_cast<uint32_t>(std::clamp(g, static_cast<double>(lo), static_cast<double>(hi)));
    while (c < hi && plane(c + 1) <= x)
      ++c;
    while (c > lo && plane(c) > x)
      --c;
    return c;
  }

  CellRef make_ref(uint32_t id, const Aabb& box) const {
    CellRef r;
    r.id = id;
    r.box = box;
    for (int k = 0; k < 3; ++k) {
      r.first[k] = static_cast<uint16_t>(first_plane_at_or_above(box.lo[k], 0, m_p.grid));
      r.last[k] = static_cast<uint16_t>(last_plane_at_or_below(box.hi[k], 0, m_p.grid));
    }
    return r;
  }

  void node(std::vector<CellRef>& refs, const CellBox& cb, uint32_t depth) {
    const Aabb box = world(cb);
    const float kt = m_p.kd.traversal_cost, ki = m_p.kd.intersect_cost;
    const size_t n = refs.size();
    float best_cost = ki * static_cast<float>(n);
    int best_axis = -1;
    uint32_t best_c = 0;
    if (n > 0 && static_cast<int>(depth) < m_max_depth) {
      const float inv_area = 1.0f / box.area();
      const glm::vec3 e = box.hi - box.lo;
      for (int k = 0; k < 3; ++k) {
        const uint32_t lo = cb.lo[k], hi = cb.hi[k];
        if (hi - lo < 2)
          continue;
        // left of plane c when lo <= plane(c); right when hi >= plane(c) (touching: both).
        m_lo_hist.assign(hi - lo + 1, 0);
        m_hi_hist.assign(hi - lo + 1, 0);
        for (const CellRef& r : refs) {
          ++m_lo_hist[std::clamp<uint32_t>(r.first[k], lo, hi) - lo];
          ++m_hi_hist[std::clamp<uint32_t>(r.last[k], lo, hi) - lo];
        }
        // NR(c) = #{hi index >= c}: suffix sums.
        for (uint32_t i = hi - lo; i-- > 0;)
          m_hi_hist[i] += m_hi_hist[i + 1];
        const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
        const float cross = e[k1] * e[k2], side = e[k1] + e[k2];
        size_t nl = m_lo_hist[0];
        for (uint32_t c = lo + 1; c < hi; ++c) {
          nl += m_lo_hist[c - lo];
          const size_t nr = m_hi_hist[c - lo];
          const float p = plane(c);
          const float al = 2.0f * (cross + (p - box.lo[k]) * side) * inv_area;
          const float ar = 2.0f * (cross + (box.hi[k] - p) * side) * inv_area;
          float cost = kt + ki * (al * static_cast<float>(nl) + ar * static_cast<float>(nr));
          if (nl == 0 || nr == 0)
            cost *= m_p.kd.empty_bonus;
          if (cost < best_cost) {
            best_cost = cost;
            best_axis = k;
            best_c = c;
          }
        }
      }
    }
    if (best_axis < 0) {
      make_group(refs, cb, box, depth);
      return;
    }
    const int k = best_axis;
    const float p = plane(best_c);
    CellBox lcb = cb, rcb = cb;
    lcb.hi[k] = best_c;
    rcb.lo[k] = best_c;
    Aabb lbox = box, rbox = box;
    lbox.hi[k] = p;
    rbox.lo[k] = p;
    std::vector<CellRef> left, right;
    left.reserve(refs.size() / 2 + 16);
    right.reserve(refs.size() / 2 + 16);
    for (const CellRef& r : refs) {
      const bool l = r.box.lo[k] <= p, rr = r.box.hi[k] >= p;
      if (l && rr) {
        Aabb lfb = r.box.intersection(lbox), rfb = r.box.intersection(rbox);
        left.push_back(make_ref(r.id, KdBuilder::clip(m_tris[r.id], lbox, lfb)));
        right.push_back(make_ref(r.id, KdBuilder::clip(m_tris[r.id], rbox, rfb)));
      } else if (l) {
        left.push_back(r);
      } else {
        right.push_back(r);
      }
    }
    std::vector<CellRef>().swap(refs);
    node(left, lcb, depth + 1);
    node(right, rcb, depth + 1);
  }

  void make_group(const std::vector<CellRef>& cell_refs, const CellBox& cb, const Aabb& box,
                  uint32_t depth) {
    m_refs.clear();
    for (const CellRef& r : cell_refs)
      m_refs.push_back({r.id, r.box});
    const std::vector<TriRef>& refs = m_refs;
    GrugGroup g{};
    for (int k = 0; k < 3; ++k) {
      g.lo[k] = box.lo[k];
      g.hi[k] = box.hi[k];
    }
    if (m_bvh) {
      // The BVH's boxes: each triangle's own box within the group's, exact (min and max only),
      // so that no box is smaller than the part of its triangle inside the group.
      for (TriRef& r : m_refs) {
        Aabb tb;
        for (const glm::vec3& v : m_tris[r.id])
          tb.extend(v);
        const Aabb b = tb.intersection(box);
        if (!b.empty()) // else rounding of the clip: keep the clipped box
          r.box = b;
      }
      BvhStats st;
      g.root = m_bvh->build(refs, m_out.bvh_subtrees, st);
      m_out.bvh_subtree_stats.merge(st);
    } else {
      KdStats st;
      g.root = m_sub.build(refs, box, m_out.subtrees, st);
      m_out.subtree_stats.merge(st);
    }
    g.tri_count = static_cast<uint32_t>(refs.size());
    m_out.empty_groups += refs.empty();
    m_out.top_depth = std::max(m_out.top_depth, depth);
    m_out.groups.push_back(g);
    m_cells.push_back(cb);
  }

  void run(const std::vector<uint8_t>& excluded) {
    std::vector<CellRef> refs;
    refs.reserve(m_tris.size());
    const Aabb cube{glm::vec3(-1.0f), glm::vec3(1.0f)};
    for (size_t i = 0; i < m_tris.size(); ++i) {
      if (!excluded.empty() && excluded[i])
        continue;
      Aabb b;
      for (const glm::vec3& v : m_tris[i])
        b.extend(v);
      b = b.intersection(cube);
      if (!b.empty())
        refs.push_back(make_ref(static_cast<uint32_t>(i), b));
    }
    m_max_depth = KdBuilder::auto_depth(refs.size());
    const uint32_t g = m_p.grid;
    node(refs, CellBox{{0, 0, 0}, {g, g, g}}, 0);
  }

  void fill_hash() {
    const uint64_t g = m_p.grid;
    const uint32_t eb = m_out.entry_bytes;
    m_out.hash = std::make_shared<std::vector<uint8_t>>(g * g * g * eb);
    uint8_t* data = m_out.hash->data();
    std::vector<uint8_t> row;
    for (size_t gi = 0; gi < m_cells.size(); ++gi) {
      const CellBox& c = m_cells[gi];
      const uint32_t len = c.hi[2] - c.lo[2];
      row.resize(size_t{len} * eb);
      const uint32_t v32 = static_cast<uint32_t>(gi);
      const uint16_t v16 = static_cast<uint16_t>(gi);
      for (uint32_t i = 0; i < len; ++i)
        std::memcpy(row.data() + size_t{i} * eb,
                    eb == 4 ? static_cast<const void*>(&v32) : static_cast<const void*>(&v16), eb);
      if (m_out.cell_order == grug::CellOrder::XMAJOR) { // a group's z runs are contiguous
        for (uint32_t ix = c.lo[0]; ix < c.hi[0]; ++ix)
          for (uint32_t iy = c.lo[1]; iy < c.hi[1]; ++iy)
            std::memcpy(data + m_out.cell_id(ix, iy, c.lo[2]) * eb, row.data(), row.size());
        continue;
      }
      for (uint32_t ix = c.lo[0]; ix < c.hi[0]; ++ix)
        for (uint32_t iy = c.lo[1]; iy < c.hi[1]; ++iy)
          for (uint32_t iz = c.lo[2]; iz < c.hi[2]; ++iz)
            std::memcpy(data + m_out.cell_id(ix, iy, iz) * eb, row.data(), eb);
    }
  }

private:
  const std::vector<Triangle>& m_tris;
  const GrugParams& m_p;
  GrugStructure& m_out;
  KdBuilder m_sub;
  std::optional<BvhBuilder> m_bvh; ///< with BVH subtrees
  float m_h;
  int m_max_depth = 0;
  std::vector<CellBox> m_cells;
  std::vector<size_t> m_lo_hist, m_hi_hist;
  std::vector<TriRef> m_refs;
};

} // namespace

uint32_t GrugStructure::entry(uint64_t cell) const {
  const uint8_t* p = hash->data() + cell * entry_bytes;
  if (entry_bytes == 2) {
    uint16_t v;
    std::memcpy(&v, p, 2);
    return v;
  }
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

uint64_t GrugStructure::memory_bytes() const {
  return (hash ? hash->size() : 0) + groups.size() * sizeof(GrugGroup) +
         subtrees.nodes.size() * sizeof(GrugKdNode) + subtrees.indices.size() * sizeof(uint32_t) +
         bvh_subtrees.nodes.size() * sizeof(GrugBvhNode) +
         bvh_subtrees.indices.size() * sizeof(uint32_t);
}

GrugStructure GrugBuilder::build(const std::vector<Triangle>& tris,
                                 const std::vector<uint8_t>& excluded, const GrugParams& params) {
  const uint32_t g = params.grid;
  const uint32_t lo = 1u << grug::COMPILER_GRID_LOG2_MIN, hi = 1u << grug::GRID_LOG2_MAX;
  if (g < lo || g > hi || (g & (g - 1)) != 0)
    throw SceneError(fmt::format("GrUG grid {}: must be a power of two from {} to {}", g, lo, hi));
  GrugStructure out;
  out.grid = g;
  out.subtree = params.subtree;
  out.cell_order = params.cell_order;
  while ((1u << out.grid_log2) < g)
    ++out.grid_log2;
  Constrained c(tris, params, out);
  c.run(excluded);
  const size_t groups = out.groups.size();
  if (params.entry == HashEntrySize::TWO && groups > 65536)
    throw SceneError(fmt::format("GrUG grid {}: {} groups do not fit 2-byte hash entries "
                                 "(at most 65536); use 4-byte entries",
                                 g, groups));
  out.entry_bytes = params.entry == HashEntrySize::FOUR || groups > 65536 ? 4 : 2;
  c.fill_hash();
  return out;
}

} // namespace scene
