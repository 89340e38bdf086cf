/* In-memory layout of a compiled scene, shared by the scene compiler (C++), the platform
   and the firmware (C). Every structure is little-endian, 4-byte aligned, fixed width.

   Regions (placed by the scene compiler from PLATFORM_BOOT_DESCRIPTOR = 0x9000_0000):
     boot          GrugBootDescriptor, at the fixed address, first
     triangles     GrugWaldTriangle[triangle_count], indexed by triangle id
     kd.nodes      GrugKdNode[], the baseline kd-tree; root at kd_root
     kd.indices    uint32_t[], triangle ids of the kd-tree leaves
     bvh.nodes     GrugBvhNode[], the baseline BVH (BVH kernel only); root at bvh_root
     bvh.indices   uint32_t[], triangle ids of its leaves
     grug.hash     one entry (2 or 4 bytes, hash_entry_bytes) per grid cell: a group index
     grug.groups   GrugGroup[group_count]
     grug.nodes    GrugKdNode[] (GrugBvhNode[] for GRUG_RUN_KERNEL_GRUG_BVH), the group subtrees
                   (GrugGroup.root indexes this array)
     grug.indices  uint32_t[], triangle ids of the group subtrees' leaves
     framebuffer   GrugHit[image_width * image_height], written by the kernels
     image         uint32_t[image_width * image_height]: shaded pixels, 0xAABBGGRR (RGBA8)
     ray_stats     GrugRayStats[image_width * image_height]: per-ray work counts
     secondary     GrugSecondary, then its hits and ray_stats regions (secondary rays only;
                   last, so that no other region moves)

   Cell id (x-major, the three axis indices concatenated, as the paper's hash does):
     b = grid_log2, N = 1 << b, cell(p) = clamp(floor((p + 1) / 2 * N), 0, N - 1) per axis,
     id = (ix << (2 * b)) | (iy << b) | iz; entry address = hash.base + id * hash_entry_bytes.

   kd node (8 bytes): info & 3 is the split axis (0 x, 1 y, 2 z) or GRUG_KD_LEAF (3).
     inner: data is the split position (float bits); the children are nodes info >> 2
            (below the split) and (info >> 2) + 1 (above it).
     leaf:  data is the offset of the leaf's first triangle id in the indices region,
            info >> 2 the number of triangles.

   BVH node (32 bytes; scenes/bvh_builder.h, firmware/include/bvh_traverse.h): lo[3], hi[3] the
   node's box (closed, containing its children's boxes and its triangles' boxes);
   info & 3 is the axis the builder partitioned along (0 x, 1 y, 2 z; informational, the
   traversal orders the children by their entry distance) or GRUG_BVH_LEAF (3).
     inner: data is the first child; the second is data + 1 (children adjacent).
     leaf:  data is the offset of the leaf's first triangle id in the indices array,
            info >> 2 the number of triangles (ascending ids).
   Not yet a region of the memory image or a field of the boot descriptor. */
#ifndef GRUG_LAYOUT_H
#define GRUG_LAYOUT_H

#include <stdint.h>

#ifdef __cplusplus
#define GRUG_STATIC_ASSERT(c, m) static_assert(c, m)
#include <cstddef>
#else
#define GRUG_STATIC_ASSERT(c, m) _Static_assert(c, m)
#include <stddef.h>
#endif

#define GRUG_BOOT_MAGIC 0x47555247u /* "GRUG" little-endian */
#define GRUG_LAYOUT_VERSION 4u
#define GRUG_REGION_ALIGN 64u /* every region starts on a 64-byte boundary */

#define GRUG_KD_LEAF 3u
#define GRUG_KD_AXIS_MASK 3u
#define GRUG_KD_SHIFT 2u
#define GRUG_KD_MAX_CHILD ((1u << 30) - 1u)

#define GRUG_BVH_LEAF 3u
#define GRUG_BVH_AXIS_MASK 3u
#define GRUG_BVH_SHIFT 2u
#define GRUG_BVH_MAX_COUNT ((1u << 30) - 1u) /* triangles of one leaf */

#define GRUG_NO_HIT 0xFFFFFFFFu /* GrugHit.tri_id of a ray that hit nothing */
/* GrugHit.tri_id of a secondary ray that was not traced: its primary ray missed, or (a shadow
   ray) the light is behind the surface. */
#define GRUG_NOT_TRACED 0xFFFFFFFEu
/* GrugHit.tri_id of an occluded secondary ray (t 0): the any-hit queries (kd_occluded,
   bvh_occluded) stop at the first occluder without saying which. */
#define GRUG_OCCLUDED 0xFFFFFFFDu
#define GRUG_MAX_AO_RAYS 64u /* GrugBootDescriptor.ao_rays at most */

/* Hash-table index order (GrugBootDescriptor.cell_order, the unit's CONFIG.CELL_ORDER): x-major
   as above, or Morton: bit i of iz, iy, ix at 3i, 3i + 1, 3i + 2. */
#define GRUG_CELL_ORDER_XMAJOR 0u
#define GRUG_CELL_ORDER_MORTON 1u

/* GrugBootDescriptor.run_kernel: which frame kernel the host program launches. */
#define GRUG_RUN_KERNEL_KDTREE 0u   /* stack-based kd-tree traversal from the root (baseline) */
#define GRUG_RUN_KERNEL_GRUG 1u     /* the paper's Algorithm 1 with the GrUG instruction */
#define GRUG_RUN_KERNEL_BVH 2u      /* stack-based BVH traversal from the root (second baseline) */
#define GRUG_RUN_KERNEL_GRUG_BVH 3u /* Algorithm 1 with a BVH per group (grug_nodes: BVH nodes) */

typedef struct GrugKdNode {
  uint32_t data; /* inner: split position (float bits); leaf: first index offset */
  uint32_t info; /* axis | child << 2 (inner), GRUG_KD_LEAF | count << 2 (leaf) */
} GrugKdNode;

typedef struct GrugBvhNode {
  float lo[3]; /* the node's box */
  float hi[3];
  uint32_t data; /* inner: first child (the second is data + 1); leaf: first index offset */
  uint32_t info; /* axis (inner), GRUG_BVH_LEAF | count << 2 (leaf) */
} GrugBvhNode;

/* Wald's precomputed triangle (projection method, Wald's thesis 2004, sec. 7.1):
   k is the dominant axis of the normal, u = (k + 1) % 3, v = (k + 2) % 3.
   t = (n_d - o[k] - n_u o[u] - n_v o[v]) / (d[k] + n_u d[u] + n_v d[v]);
   with h = o + t d, beta = b_nu h[u] + b_nv h[v] + b_d, gamma = c_nu h[u] + c_nv h[v] + c_d;
   hit when beta >= 0, gamma >= 0, beta + gamma <= 1. */
typedef struct GrugWaldTriangle {
  float n_u, n_v, n_d;
  uint32_t k;
  float b_nu, b_nv, b_d;
  uint32_t tri_id;
  float c_nu, c_nv, c_d;
  uint32_t reserved;
} GrugWaldTriangle;

/* A GrUG group: its box (cell-aligned, normalised coordinates) and its subtree root. */
typedef struct GrugGroup {
  float lo[3];
  float hi[3];
  uint32_t root;      /* index into grug.nodes */
  uint32_t tri_count; /* triangle references in the subtree (0: empty group) */
} GrugGroup;

typedef struct GrugHit {
  float t;
  uint32_t tri_id; /* GRUG_NO_HIT on a miss */
} GrugHit;

/* Work of one primary ray, written by the frame kernels (the native reference tracers count
   the same quantities, so they compare ray by ray). */
typedef struct GrugRayStats {
  uint32_t inner_steps; /* kd-tree inner nodes visited (down-traversal steps) */
  uint32_t leaves;      /* kd-tree leaves visited */
  uint32_t tests;       /* ray-triangle tests */
  uint32_t groups;      /* GrUG loop iterations (groups visited); 0 for the kd-tree kernel */
} GrugRayStats;

typedef struct GrugRegion {
  uint32_t base; /* physical address; 0 when the region is absent */
  uint32_t size; /* bytes */
} GrugRegion;

/* Secondary rays (docs/frame.md, "Secondary rays"): after the primary pass a second launch,
   one thread per traced pixel, traces from each primary hit a shadow ray toward `light`
   (shadow_rays 1) and ao_rays ambient-occlusion rays of length ao_distance (secondary_rays.h),
   and shades the pixel with them. Secondary ray j of pixel p is entry
   p * (shadow_rays + ao_rays) + j of `hits` and `ray_stats`, the shadow ray first. */
typedef struct GrugSecondary {
  uint32_t shadow_rays; /* 0 or 1 */
  uint32_t ao_rays;     /* 0..GRUG_MAX_AO_RAYS */
  float light[3];       /* the point light, normalised coordinates */
  float ao_distance;    /* normalised units */
  float tnear;          /* secondary rays count hits at t >= tnear (no self-hit) */
  uint32_t ao_seed;     /* seed of the AO directions' hash */
  GrugRegion hits;      /* GrugHit per secondary ray: the occluder, GRUG_NO_HIT or
                           GRUG_NOT_TRACED */
  GrugRegion ray_stats; /* GrugRayStats per secondary ray */
} GrugSecondary;

/* Pinhole camera: the primary ray of pixel (x, y), y = 0 the top row, is
   origin + t * dir with dir = corner + (x + 0.5f) * du + (y + 0.5f) * dv, evaluated
   per component as ((corner + fx * du) + fy * dv) without fused multiply-add; corner is
   the direction to the top-left corner of the image plane. */
typedef struct GrugBootDescriptor {
  uint32_t magic;   /* GRUG_BOOT_MAGIC */
  uint32_t version; /* GRUG_LAYOUT_VERSION */
  uint32_t descriptor_size;
  uint32_t triangle_count;
  GrugRegion triangles;
  GrugRegion kd_nodes;
  GrugRegion kd_indices;
  GrugRegion grug_hash;
  GrugRegion grug_groups;
  GrugRegion grug_nodes;
  GrugRegion grug_indices;
  GrugRegion framebuffer;
  uint32_t kd_root;
  uint32_t group_count;
  uint32_t grid_log2;        /* 7, 8 or 9 */
  uint32_t hash_entry_bytes; /* 2 or 4 */
  float scene_lo[3];         /* bounds of the normalised triangles */
  float scene_hi[3];
  float cam_origin[3];
  float cam_corner[3];
  float cam_du[3];
  float cam_dv[3];
  uint32_t image_width;
  uint32_t image_height;
  float norm_center[3]; /* p_normalised = (p_scene - norm_center) * norm_scale */
  float norm_scale;
  GrugRegion image;       /* shaded pixels (RGBA8), written by the frame kernels */
  GrugRegion ray_stats;   /* GrugRayStats per ray */
  uint32_t run_kernel;    /* GRUG_RUN_KERNEL_*: the kernel the host program launches */
  uint32_t ray_count;     /* threads to launch: image_width * image_height, or ray_list's length */
  GrugRegion ray_list;    /* absent (base 0): thread t traces pixel t; else uint32_t pixel
                             indices, thread t traces pixel ray_list[t] (e.g. the visible rays) */
  uint32_t cell_order;    /* GRUG_CELL_ORDER_*: how grug_hash is indexed */
  uint32_t bvh_root;      /* GRUG_RUN_KERNEL_BVH: the root of bvh_nodes */
  GrugRegion secondary;   /* GrugSecondary, or absent (base 0): no secondary rays */
  GrugRegion bvh_nodes;   /* GrugBvhNode[]: the baseline BVH (GRUG_RUN_KERNEL_BVH) */
  GrugRegion bvh_indices; /* uint32_t[]: triangle ids of its leaves */
} GrugBootDescriptor;

GRUG_STATIC_ASSERT(sizeof(GrugKdNode) == 8, "kd node is 8 bytes");
GRUG_STATIC_ASSERT(sizeof(GrugBvhNode) == 32, "BVH node is 32 bytes");
GRUG_STATIC_ASSERT(offsetof(GrugBvhNode, hi) == 12, "box corners first");
GRUG_STATIC_ASSERT(offsetof(GrugBvhNode, data) == 24, "box is 24 bytes");
GRUG_STATIC_ASSERT(offsetof(GrugBvhNode, info) == 28, "info last");
GRUG_STATIC_ASSERT(sizeof(GrugWaldTriangle) == 48, "Wald triangle is 48 bytes");
GRUG_STATIC_ASSERT(offsetof(GrugWaldTriangle, k) == 12, "k after the plane");
GRUG_STATIC_ASSERT(offsetof(GrugWaldTriangle, tri_id) == 28, "id in the first pad slot");
GRUG_STATIC_ASSERT(offsetof(GrugWaldTriangle, c_nu) == 32, "c edge third");
GRUG_STATIC_ASSERT(sizeof(GrugGroup) == 32, "group record is 32 bytes");
GRUG_STATIC_ASSERT(offsetof(GrugGroup, root) == 24, "box is 24 bytes");
GRUG_STATIC_ASSERT(sizeof(GrugHit) == 8, "hit record is 8 bytes");
GRUG_STATIC_ASSERT(sizeof(GrugRegion) == 8, "region is 8 bytes");
GRUG_STATIC_ASSERT(offsetof(GrugBootDescriptor, triangles) == 16, "regions after header");
GRUG_STATIC_ASSERT(offsetof(GrugBootDescriptor, kd_root) == 80, "roots after regions");
GRUG_STATIC_ASSERT(offsetof(GrugBootDescriptor, scene_lo) == 96, "scene box");
GRUG_STATIC_ASSERT(offsetof(GrugBootDescriptor, cam_origin) == 120, "camera");
GRUG_STATIC_ASSERT(offsetof(GrugBootDescriptor, image_width) == 168, "image size");
GRUG_STATIC_ASSERT(offsetof(GrugBootDescriptor, norm_center) == 176, "normalisation");
GRUG_STATIC_ASSERT(sizeof(GrugRayStats) == 16, "ray stats are 16 bytes");
GRUG_STATIC_ASSERT(offsetof(GrugBootDescriptor, image) == 192, "frame outputs");
GRUG_STATIC_ASSERT(offsetof(GrugBootDescriptor, run_kernel) == 208, "run choice");
GRUG_STATIC_ASSERT(offsetof(GrugBootDescriptor, ray_list) == 216, "ray list after the count");
GRUG_STATIC_ASSERT(offsetof(GrugBootDescriptor, secondary) == 232, "secondary rays last");
GRUG_STATIC_ASSERT(offsetof(GrugBootDescriptor, bvh_nodes) == 240, "BVH after secondary rays");
GRUG_STATIC_ASSERT(sizeof(GrugBootDescriptor) == 256, "boot descriptor is 256 bytes");
GRUG_STATIC_ASSERT(sizeof(GrugSecondary) == 48, "secondary-ray block is 48 bytes");
GRUG_STATIC_ASSERT(offsetof(GrugSecondary, hits) == 32, "secondary outputs");

#endif
