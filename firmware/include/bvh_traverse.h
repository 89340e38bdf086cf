/* Stack-based ordered BVH traversal with Wald's intersection, for the BVH baseline (from the
   root) and GrUG with BVH group subtrees, shared by the firmware kernels and the native
   reference tracer (scenes/bvh_tracer.cpp) so that both visit the same nodes and return the
   same hit bit for bit, as kd_traverse.h does for the kd-tree. Nodes are GrugBvhNode
   (grug_layout.h), built by scenes/bvh_builder.cpp. Documented in docs/scene.md, "BVH traversal".
   C and C++ include this file; static inline, fixed-width types, build with -ffp-contract=off. */
#ifndef BVH_TRAVERSE_H
#define BVH_TRAVERSE_H

#include <stdint.h>

#include "grug_layout.h"
#include "kd_traverse.h" /* KdTraverseCounts */
#include "wald_intersect.h"

/* The triangle test: wald_intersect unless the includer names another function with the same
   signature and result (a kernel's non-inlined wrapper, so that intersection is counted apart). */
#ifndef BVH_TRAVERSE_INTERSECT
#define BVH_TRAVERSE_INTERSECT wald_intersect
#endif

/* Pending far children: at most one per inner node on the path from the root, so a tree of
   depth <= BVH_TRAVERSE_STACK (the builder's limit, BvhBuilder::MAX_DEPTH) cannot overflow it.
   The push's bound check guards against foreign data only. */
#define BVH_TRAVERSE_STACK 64

/* 1 + 2 gamma_3 (gamma_3 = 3u / (1 - 3u), u = 2^-24), as float: 1 + 3 * 2^-23. Each slab
   distance is within gamma_3 of its exact value, so a box is entered when
   enter <= exit * BVH_TRAVERSE_ROBUST whenever the exact ray meets it (Ize 2013; pbrt-v4's
   Bounds3::IntersectP): rounding never culls a box the ray touches, e.g. a flat box around an
   axis-aligned triangle, for t >= 0. */
#define BVH_TRAVERSE_ROBUST 1.00000036f

/* Slab test of the ray against the node's box (closed) over [t_lo, t_far] (t_lo >= 0): nonzero
   when the ray meets it there (conservatively, see BVH_TRAVERSE_ROBUST), with the entry
   max(t_lo, slab entries) in *t_enter. An axis with d == 0 needs lo <= o <= hi. */
static inline int bvh_box_enter(const GrugBvhNode* n, const float o[3], const float d[3],
                                const float inv_d[3], float t_lo, float t_far, float* t_enter) {
  float n0 = t_lo;
  float n1 = t_far;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0f) {
      if (o[k] < n->lo[k] || o[k] > n->hi[k])
        return 0;
      continue;
    }
    float tn = (n->lo[k] - o[k]) * inv_d[k];
    float tf = (n->hi[k] - o[k]) * inv_d[k];
    if (tn > tf) {
      const float s = tn;
      tn = tf;
      tf = s;
    }
    if (tn > n0)
      n0 = tn;
    if (tf < n1)
      n1 = tf;
  }
  *t_enter = n0;
  return n0 <= n1 * BVH_TRAVERSE_ROBUST;
}

/* The traversal of bvh_traverse (any_hit 0) and bvh_occluded (any_hit 1). From the root (its
   box tested first): at an inner node both children's boxes are tested over
   [t_lo, min(t_hi, closest hit)]; when both are entered the nearer (smaller entry; the first
   child on a tie) is visited and the other pushed with its entry, else the one entered. A
   leaf tests its triangles in order. A popped node is skipped when its entry is beyond the
   closest hit (times BVH_TRAVERSE_ROBUST). any_hit returns at the first triangle hit with t in
   [t_lo, t_hi], leaving `hit` as it was. Always inlined: each caller gets its own copy,
   compiled with its constant flag. */
__attribute__((always_inline)) static inline int
bvh_walk(const GrugBvhNode* nodes, const uint32_t* indices, const GrugWaldTriangle* tris,
         uint32_t root, const float o[3], const float d[3], const float inv_d[3], float t_lo,
         float t_hi, GrugHit* hit, KdTraverseCounts* c, int any_hit) {
  struct {
    uint32_t node;
    float t;
  } stack[BVH_TRAVERSE_STACK];
  int sp = 0;
  float best = hit->tri_id != GRUG_NO_HIT ? hit->t : __builtin_inff();
  int found = 0;
  float t_enter;
  if (!bvh_box_enter(&nodes[root], o, d, inv_d, t_lo, best < t_hi ? best : t_hi, &t_enter))
    return 0;
  uint32_t node = root;
  for (;;) {
    const GrugBvhNode* n = &nodes[node];
    if ((n->info & GRUG_BVH_AXIS_MASK) != GRUG_BVH_LEAF) {
      ++c->inner_steps;
      const uint32_t a = n->data;
      const float t_far = best < t_hi ? best : t_hi;
      float ta = 0.0f;
      float tb = 0.0f;
      const int ha = bvh_box_enter(&nodes[a], o, d, inv_d, t_lo, t_far, &ta);
      const int hb = bvh_box_enter(&nodes[a + 1u], o, d, inv_d, t_lo, t_far, &tb);
      if (ha && hb) {
        const int b_first = tb < ta;
        if (sp < BVH_TRAVERSE_STACK) {
          stack[sp].node = b_first ? a : a + 1u;
          stack[sp].t = b_first ? ta : tb;
          ++sp;
        }
        node = b_first ? a + 1u : a;
        continue;
      }
      if (ha || hb) {
        node = ha ? a : a + 1u;
        continue;
      }
    } else {
      ++c->leaves;
      const uint32_t base = n->data;
      const uint32_t count = n->info >> GRUG_BVH_SHIFT;
      for (uint32_t i = 0; i < count; ++i) {
        const GrugWaldTriangle* w = &tris[indices[base + i]];
        ++c->tests;
        if (BVH_TRAVERSE_INTERSECT(w, o, d, t_lo, t_hi, &best)) {
          if (any_hit)
            return 1;
          hit->t = best;
          hit->tri_id = w->tri_id;
          found = 1;
        }
      }
    }
    /* The nearest pending node still before the closest hit. */
    for (;;) {
      if (sp == 0)
        return found;
      --sp;
      if (stack[sp].t <= best * BVH_TRAVERSE_ROBUST)
        break;
    }
    node = stack[sp].node;
  }
}

/* Closest hit with t in [t_lo, t_hi] (t_lo >= 0) in the BVH at `root`. `hit` is updated only by
   a hit closer than hit->t (when hit->tri_id != GRUG_NO_HIT); returns nonzero when it was.
   nodes/indices/tris are a BVH's node and leaf index arrays and the scene's Wald triangles.
   Counts inner nodes visited (inner_steps), leaves visited and triangle tests. */
static inline int bvh_traverse(const GrugBvhNode* nodes, const uint32_t* indices,
                               const GrugWaldTriangle* tris, uint32_t root, const float o[3],
                               const float d[3], const float inv_d[3], float t_lo, float t_hi,
                               GrugHit* hit, KdTraverseCounts* c) {
  return bvh_walk(nodes, indices, tris, root, o, d, inv_d, t_lo, t_hi, hit, c, 0);
}

/* Any hit (shadow and ambient-occlusion rays): nonzero as soon as a triangle of the BVH at
   `root` is hit with t in [t_lo, t_hi] (t_lo >= 0), visiting nodes in bvh_traverse's order. */
static inline int bvh_occluded(const GrugBvhNode* nodes, const uint32_t* indices,
                               const GrugWaldTriangle* tris, uint32_t root, const float o[3],
                               const float d[3], const float inv_d[3], float t_lo, float t_hi,
                               KdTraverseCounts* c) {
  GrugHit none = {0.0f, GRUG_NO_HIT};
  return bvh_walk(nodes, indices, tris, root, o, d, inv_d, t_lo, t_hi, &none, c, 1);
}

#endif
