/* Stack-based front-to-back kd-tree traversal (pbrt / Radius-CUDA style) with Wald's
   intersection, shared by the firmware kernels (the baseline from the root, and the GrUG
   kernel's per-group subtrees) and the native reference tracers (scenes/kd_tracer.cpp), so
   that both visit the same nodes and return the same hit bit for bit. Documented in
   docs/scene.md, "Reference tracers". Build with -ffp-contract=off. */
#ifndef KD_TRAVERSE_H
#define KD_TRAVERSE_H

#include <stdint.h>

#include "grug_layout.h"
#include "wald_intersect.h"

/* The triangle test kd_traverse calls: wald_intersect unless the includer names another
   function with the same signature and result (the frame kernels name a non-inlined wrapper
   so that intersection instructions are counted apart from traversal). */
#ifndef KD_TRAVERSE_INTERSECT
#define KD_TRAVERSE_INTERSECT wald_intersect
#endif

/* Deeper than any tree the builder makes (depth <= 60); a push beyond it is dropped. */
#define KD_TRAVERSE_STACK 64

/* Work counted by one traversal (added to, never reset). */
typedef struct KdTraverseCounts {
  uint32_t inner_steps; /* inner nodes visited (down-traversal steps) */
  uint32_t leaves;      /* leaves visited */
  uint32_t tests;       /* triangle tests */
} KdTraverseCounts;

/* Slab test of the ray against box [lo, hi] (closed), clipped to t >= 0: nonzero when the
   ray meets it, with the interval in *t0, *t1. An axis with d == 0 needs lo <= o <= hi. */
static inline int kd_clip_box(const float o[3], const float d[3], const float inv_d[3],
                              const float lo[3], const float hi[3], float* t0, float* t1) {
  float n0 = 0.0f;
  float n1 = __builtin_inff();
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0f) {
      if (o[k] < lo[k] || o[k] > hi[k])
        return 0;
      continue;
    }
    float tn = (lo[k] - o[k]) * inv_d[k];
    float tf = (hi[k] - o[k]) * inv_d[k];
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
  *t0 = n0;
  *t1 = n1;
  return n0 <= n1;
}

/* Closest hit with t in [t_lo, t_hi] in the tree at `root` over the ray interval [t0, t1].
   `hit` is updated only by a hit closer than hit->t (when hit->tri_id != GRUG_NO_HIT);
   returns nonzero when it was. nodes/indices/tris are the scene's kd node, leaf index and
   Wald triangle arrays (grug_layout.h). */
static inline int kd_traverse(const GrugKdNode* nodes, const uint32_t* indices,
                              const GrugWaldTriangle* tris, uint32_t root, const float o[3],
                              const float d[3], const float inv_d[3], float t0, float t1,
                              float t_lo, float t_hi, GrugHit* hit, KdTraverseCounts* c) {
  struct {
    uint32_t node;
    float t0, t1;
  } stack[KD_TRAVERSE_STACK];
  int sp = 0;
  uint32_t node = root;
  float best = hit->tri_id != GRUG_NO_HIT ? hit->t : __builtin_inff();
  int found = 0;
  for (;;) {
    if (best < t0)
      break;
    const GrugKdNode n = nodes[node];
    const uint32_t axis = n.info & GRUG_KD_AXIS_MASK;
    if (axis != GRUG_KD_LEAF) {
      ++c->inner_steps;
      float split;
      __builtin_memcpy(&split, &n.data, sizeof split);
      const uint32_t child = n.info >> GRUG_KD_SHIFT;
      const int below_first = o[axis] < split || (o[axis] == split && d[axis] <= 0.0f);
      const uint32_t first = below_first ? child : child + 1u;
      const uint32_t second = below_first ? child + 1u : child;
      if (d[axis] == 0.0f) {
        node = first;
        continue;
      }
      const float t_split = (split - o[axis]) * inv_d[axis];
      if (t_split <= 0.0f) {
        /* A ray that starts on the plane (t_split 0 at t0 0) runs in `first` and meets `second`
           at t = 0 only, where the triangles lying in the plane may be (they go to one side). */
        if (t_split == 0.0f && t0 == 0.0f && sp < KD_TRAVERSE_STACK) {
          stack[sp].node = second;
          stack[sp].t0 = 0.0f;
          stack[sp].t1 = 0.0f;
          ++sp;
        }
        node = first;
      } else if (t_split > t1) {
        node = first;
      } else if (t_split < t0) {
        node = second;
      } else {
        if (sp < KD_TRAVERSE_STACK) {
          stack[sp].node = second;
          stack[sp].t0 = t_split;
          stack[sp].t1 = t1;
          ++sp;
        }
        node = first;
        t1 = t_split;
      }
      continue;
    }
    ++c->leaves;
    const uint32_t base = n.data;
    const uint32_t count = n.info >> GRUG_KD_SHIFT;
    for (uint32_t i = 0; i < count; ++i) {
      const GrugWaldTriangle* w = &tris[indices[base + i]];
      ++c->tests;
      if (KD_TRAVERSE_INTERSECT(w, o, d, t_lo, t_hi, &best)) {
        hit->t = best;
        hit->tri_id = w->tri_id;
        found = 1;
      }
    }
    if (sp == 0)
      break;
    --sp;
    node = stack[sp].node;
    t0 = stack[sp].t0;
    t1 = stack[sp].t1;
  }
  return found;
}

/* Any hit (shadow and ambient-occlusion rays): nonzero as soon as a triangle of the tree at
   `root` is hit with t in [t_lo, t_hi]. The nodes over the ray interval [t0, t1] are visited as
   kd_traverse visits them (front to back, the same rule at each split; pass t0 >= t_lo and
   t1 <= t_hi to skip the nodes outside), without its closest-hit cut-off. Its own loop, not a
   body shared with kd_traverse through a flag: that changes the RV32 code GCC emits for
   kd_traverse (always inlined 10 instructions fewer, else a clone with 4 more), and the frame
   statistics count the kernels' instructions. */
static inline int kd_occluded(const GrugKdNode* nodes, const uint32_t* indices,
                              const GrugWaldTriangle* tris, uint32_t root, const float o[3],
                              const float d[3], const float inv_d[3], float t0, float t1,
                              float t_lo, float t_hi, KdTraverseCounts* c) {
  struct {
    uint32_t node;
    float t0, t1;
  } stack[KD_TRAVERSE_STACK];
  int sp = 0;
  uint32_t node = root;
  for (;;) {
    const GrugKdNode n = nodes[node];
    const uint32_t axis = n.info & GRUG_KD_AXIS_MASK;
    if (axis != GRUG_KD_LEAF) {
      ++c->inner_steps;
      float split;
      __builtin_memcpy(&split, &n.data, sizeof split);
      const uint32_t child = n.info >> GRUG_KD_SHIFT;
      const int below_first = o[axis] < split || (o[axis] == split && d[axis] <= 0.0f);
      const uint32_t first = below_first ? child : child + 1u;
      const uint32_t second = below_first ? child + 1u : child;
      if (d[axis] == 0.0f) {
        node = first;
        continue;
      }
      const float t_split = (split - o[axis]) * inv_d[axis];
      if (t_split <= 0.0f) {
        if (t_split == 0.0f && t0 == 0.0f && sp < KD_TRAVERSE_STACK) { /* see kd_traverse */
          stack[sp].node = second;
          stack[sp].t0 = 0.0f;
          stack[sp].t1 = 0.0f;
          ++sp;
        }
        node = first;
      } else if (t_split > t1) {
        node = first;
      } else if (t_split < t0) {
        node = second;
      } else {
        if (sp < KD_TRAVERSE_STACK) {
          stack[sp].node = second;
          stack[sp].t0 = t_split;
          stack[sp].t1 = t1;
          ++sp;
        }
        node = first;
        t1 = t_split;
      }
      continue;
    }
    ++c->leaves;
    const uint32_t base = n.data;
    const uint32_t count = n.info >> GRUG_KD_SHIFT;
    for (uint32_t i = 0; i < count; ++i) {
      float best = __builtin_inff();
      ++c->tests;
      if (KD_TRAVERSE_INTERSECT(&tris[indices[base + i]], o, d, t_lo, t_hi, &best))
        return 1;
    }
    if (sp == 0)
      return 0;
    --sp;
    node = stack[sp].node;
    t0 = stack[sp].t0;
    t1 = stack[sp].t1;
  }
}

#endif
