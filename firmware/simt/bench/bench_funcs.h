/* Ray-traversal-like SIMT benchmark (bench/bench_simt): a kd split tree over the unit cube
   with a few triangles per leaf, and per thread one pseudo-random ray traversed front to back
   with a small explicit stack. Plain C, compiled into the kernel image
   (firmware/simt/bench/bench_kernels.c) and natively into bench_simt, which checks that every
   lane's result equals the host's; the kernels are built with -ffp-contract=off like the host. */
#ifndef GRUG_SIMT_BENCH_FUNCS_H
#define GRUG_SIMT_BENCH_FUNCS_H

#include <stdint.h>

#define BT_FUNC static __attribute__((noinline, unused))

#define BT_LEVELS 10                      /* interior levels of the complete tree */
#define BT_INNER ((1u << BT_LEVELS) - 1u) /* 1023 interior nodes */
#define BT_NODES (2u * BT_INNER + 1u)     /* + 1024 leaves */
#define BT_TRIS_PER_LEAF 3
#define BT_TRIS ((BT_INNER + 1u) * BT_TRIS_PER_LEAF)
#define BT_STACK 16 /* > BT_LEVELS: a path pushes at most one entry per level */
#define BT_RESULTS 4
#define BT_NO_HIT 0x7f7fffffu /* FLT_MAX: the distance of a ray that hits nothing */

/* Ray kinds: camera rays through jittered pixel samples (a warp covers a 4x4 pixel tile, so
   its rays are coherent like primary rays) or incoherent rays (random origin and direction). */
#define BT_RAYS_CAMERA 0u
#define BT_RAYS_RANDOM 1u

/* An interior node splits its cell at `split` on `axis` (0..2), children `left` < split and
   `right`; a leaf has axis -1, its triangles start at `left`, `right` of them. */
typedef struct {
  float split;
  int32_t axis;
  int32_t left;
  int32_t right;
} BtNode;

/* A triangle as vertex v0 and the edges e1 = v1 - v0, e2 = v2 - v0. */
typedef struct {
  float v0[3];
  float e1[3];
  float e2[3];
} BtTri;

/* Kernel arguments: addresses of the tree, the triangles and the output (BT_RESULTS words per
   thread), the thread count, the ray kind, the image size (camera rays: width a multiple of
   4, one pixel per thread) and a seed. */
typedef struct {
  uint32_t nodes;
  uint32_t tris;
  uint32_t out;
  uint32_t n;
  uint32_t kind;
  uint32_t width;
  uint32_t height;
  uint32_t seed;
} BtArgs;

#ifdef __cplusplus
static_assert(sizeof(BtNode) == 16, "BtNode layout");
static_assert(sizeof(BtTri) == 36, "BtTri layout");
static_assert(sizeof(BtArgs) == 32, "BtArgs layout");
#else
_Static_assert(sizeof(BtNode) == 16, "BtNode layout");
_Static_assert(sizeof(BtTri) == 36, "BtTri layout");
_Static_assert(sizeof(BtArgs) == 32, "BtArgs layout");
#endif

/* Integer mixing of a thread id and a seed into a non-zero generator state. */
static inline uint32_t bt_mix(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x ? x : 0x6d2b79f5u;
}

/* xorshift32 step and a float in [0, 1) from its top 24 bits. */
static inline uint32_t bt_next(uint32_t* s) {
  uint32_t x = *s;
  x ^= x << 13;
  x ^= x >> 17;
  x ^= x << 5;
  *s = x;
  return x;
}
static inline float bt_unit(uint32_t* s) {
  return (float)(bt_next(s) >> 8) * (1.0f / 16777216.0f);
}

static inline uint32_t bt_bits(float f) {
  uint32_t u;
  __builtin_memcpy(&u, &f, sizeof u);
  return u;
}

/* Builds the subtree of node `i` over the cell [lo, hi) (host side). */
static __attribute__((unused)) void bt_build_node(BtNode* nodes, BtTri* tris, uint32_t i,
                                                  const float lo[3], const float hi[3],
                                                  uint32_t depth, uint32_t* rng) {
  BtNode* n = &nodes[i];
  if (i < BT_INNER) {
    const int a = (int)(depth % 3u);
    /* Split somewhere in the middle half of the cell: unbalanced but never degenerate. */
    const float s = lo[a] + (hi[a] - lo[a]) * (0.25f + 0.5f * bt_unit(rng));
    float mid_hi[3] = {hi[0], hi[1], hi[2]}, mid_lo[3] = {lo[0], lo[1], lo[2]};
    mid_hi[a] = s;
    mid_lo[a] = s;
    n->split = s;
    n->axis = a;
    n->left = (int32_t)(2u * i + 1u);
    n->right = (int32_t)(2u * i + 2u);
    bt_build_node(nodes, tris, 2u * i + 1u, lo, mid_hi, depth + 1u, rng);
    bt_build_node(nodes, tris, 2u * i + 2u, mid_lo, hi, depth + 1u, rng);
    return;
  }
  const uint32_t first = (i - BT_INNER) * BT_TRIS_PER_LEAF;
  n->split = 0.0f;
  n->axis = -1;
  n->left = (int32_t)first;
  n->right = BT_TRIS_PER_LEAF;
  for (uint32_t k = 0; k < BT_TRIS_PER_LEAF; ++k) {
    float p[3][3];
    for (int v = 0; v < 3; ++v)
      for (int b = 0; b < 3; ++b)
        p[v][b] = lo[b] + (hi[b] - lo[b]) * bt_unit(rng);
    BtTri* t = &tris[first + k];
    for (int b = 0; b < 3; ++b) {
      t->v0[b] = p[0][b];
      t->e1[b] = p[1][b] - p[0][b];
      t->e2[b] = p[2][b] - p[0][b];
    }
  }
}

/* The whole tree: BT_NODES nodes, BT_TRIS triangles (host side). */
static inline void bt_build(BtNode* nodes, BtTri* tris, uint32_t seed) {
  uint32_t rng = bt_mix(seed);
  const float lo[3] = {0.0f, 0.0f, 0.0f}, hi[3] = {1.0f, 1.0f, 1.0f};
  bt_build_node(nodes, tris, 0, lo, hi, 0, &rng);
}

/* Ray of thread t: origin o, direction d (no zero component). */
static inline void bt_make_ray(const BtArgs* a, uint32_t t, float o[3], float d[3]) {
  uint32_t rng = bt_mix(t ^ (a->seed * 0x9e3779b9u));
  if (a->kind == BT_RAYS_CAMERA) {
    /* A pinhole camera in front of the cube; thread t -> pixel of a 4x4 tile per warp. */
    const uint32_t tiles_x = a->width / 4u, tile = t / 16u, in = t % 16u;
    const uint32_t px = (tile % tiles_x) * 4u + in % 4u, py = (tile / tiles_x) * 4u + in / 4u;
    const float u = ((float)px + bt_unit(&rng)) / (float)a->width;
    const float v = ((float)py + bt_unit(&rng)) / (float)a->height;
    o[0] = 0.5f;
    o[1] = 0.5f;
    o[2] = -1.5f;
    d[0] = u - 0.5f;
    d[1] = v - 0.5f;
    d[2] = 1.0f;
  } else {
    for (int k = 0; k < 3; ++k)
      o[k] = bt_unit(&rng);
    for (int k = 0; k < 3; ++k)
      d[k] = 2.0f * bt_unit(&rng) - 1.0f;
  }
  for (int k = 0; k < 3; ++k)
    if (d[k] > -1e-6f && d[k] < 1e-6f)
      d[k] = 1e-6f;
}

/* Tests the triangles of leaf `lf` (Moller-Trumbore); returns the nearest hit's triangle
   index + 1 with its distance in *best, or `hit` unchanged. */
BT_FUNC uint32_t bt_leaf(const BtNode* lf, const BtTri* tris, const float o[3], const float d[3],
                         float tmin, float tmax, float* best, uint32_t hit) {
  for (int32_t k = 0; k < lf->right; ++k) {
    const BtTri* tr = &tris[lf->left + k];
    const float px = d[1] * tr->e2[2] - d[2] * tr->e2[1];
    const float py = d[2] * tr->e2[0] - d[0] * tr->e2[2];
    const float pz = d[0] * tr->e2[1] - d[1] * tr->e2[0];
    const float det = tr->e1[0] * px + tr->e1[1] * py + tr->e1[2] * pz;
    if (det > -1e-12f && det < 1e-12f)
      continue;
    const float idet = 1.0f / det;
    const float sx = o[0] - tr->v0[0], sy = o[1] - tr->v0[1], sz = o[2] - tr->v0[2];
    const float u = (sx * px + sy * py + sz * pz) * idet;
    if (u < 0.0f || u > 1.0f)
      continue;
    const float qx = sy * tr->e1[2] - sz * tr->e1[1];
    const float qy = sz * tr->e1[0] - sx * tr->e1[2];
    const float qz = sx * tr->e1[1] - sy * tr->e1[0];
    const float v = (d[0] * qx + d[1] * qy + d[2] * qz) * idet;
    if (v < 0.0f || u + v > 1.0f)
      continue;
    const float t = (tr->e2[0] * qx + tr->e2[1] * qy + tr->e2[2] * qz) * idet;
    if (t >= tmin && t <= tmax && t < *best) {
      *best = t;
      hit = (uint32_t)(lf->left + k) + 1u;
    }
  }
  return hit;
}

/* Front-to-back traversal of ray (o, d) clipped to the unit cube. Writes BT_RESULTS words:
   nearest triangle + 1 (0: miss), its distance's bits (BT_NO_HIT on a miss), interior nodes
   visited, leaves visited. */
BT_FUNC void bt_trace(const BtNode* nodes, const BtTri* tris, const float o[3], const float d[3],
                      uint32_t* out) {
  float inv[3];
  float tmin = 0.0f, tmax = 3.0e38f;
  for (int a = 0; a < 3; ++a) {
    inv[a] = 1.0f / d[a];
    float t0 = (0.0f - o[a]) * inv[a], t1 = (1.0f - o[a]) * inv[a];
    if (t0 > t1) {
      const float t = t0;
      t0 = t1;
      t1 = t;
    }
    tmin = t0 > tmin ? t0 : tmin;
    tmax = t1 < tmax ? t1 : tmax;
  }
  float best = 3.4028234663852886e38f;
  uint32_t hit = 0, inner = 0, leaves = 0;
  if (tmin <= tmax) {
    struct {
      int32_t node;
      float tmin, tmax;
    } stack[BT_STACK];
    int sp = 0;
    int32_t n = 0;
    for (;;) {
      while (nodes[n].axis >= 0) {
        const BtNode* nd = &nodes[n];
        const int a = nd->axis;
        const float t = (nd->split - o[a]) * inv[a];
        const int below = o[a] < nd->split || (o[a] == nd->split && d[a] <= 0.0f);
        const int32_t near = below ? nd->left : nd->right, far = below ? nd->right : nd->left;
        ++inner;
        if (t >= tmax || t < 0.0f) {
          n = near;
        } else if (t <= tmin) {
          n = far;
        } else {
          stack[sp].node = far;
          stack[sp].tmin = t;
          stack[sp].tmax = tmax;
          ++sp;
          n = near;
          tmax = t;
        }
      }
      ++leaves;
      hit = bt_leaf(&nodes[n], tris, o, d, tmin, tmax, &best, hit);
      if (hit || sp == 0)
        break; /* front to back: the first leaf with a hit holds the nearest one */
      --sp;
      n = stack[sp].node;
      tmin = stack[sp].tmin;
      tmax = stack[sp].tmax;
    }
  }
  out[0] = hit;
  out[1] = hit ? bt_bits(best) : BT_NO_HIT;
  out[2] = inner;
  out[3] = leaves;
}

/* Everything thread t computes. */
static inline void bt_thread(const BtArgs* a, const BtNode* nodes, const BtTri* tris, uint32_t t,
                             uint32_t* out) {
  float o[3], d[3];
  bt_make_ray(a, t, o, d);
  bt_trace(nodes, tris, o, d, out);
}

#endif
