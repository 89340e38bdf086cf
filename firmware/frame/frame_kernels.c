/* The frame kernels (docs/frame.md): one thread per pixel of the boot descriptor's camera.
   Each generates its primary ray, traces it -- the kd-tree baseline from the root, or the
   paper's Algorithm 1 with the GrUG instruction -- and writes the hit (framebuffer), its
   work counts (ray_stats) and a shaded pixel (image).

   The algorithms are the shared headers the native reference tracers also compile
   (kd_traverse.h, wald_intersect.h, grug_traverse.h), so both give the same triangle and t
   bit for bit. The statistics group instructions by the function they execute in, by name
   prefix (models/frame/frame_run.h): trav_/kd_ traversal, isect_/wald_ intersection,
   grugsw_/grug_ the GrUG software part (Algorithm 1's loop, the post-GrUG box read and
   tmax); both kernels clip the ray to the scene box with the same trav_clip. The rest (ray
   generation, shading, stores) is "other". The wrappers below are never inlined, so no instruction
   is counted in a group it does not belong to. */
#include "frame_kernels.h"

#include "grug_insn.h"
#include "grug_layout.h"
#include "grug_traverse.h"
#include "secondary_rays.h"
#include "simt.h"
#include "wald_intersect.h"

#define NOINLINE __attribute__((noinline))

NOINLINE int isect_wald(const GrugWaldTriangle* w, const float o[3], const float d[3], float t_lo,
                        float t_hi, float* t_best);
#define KD_TRAVERSE_INTERSECT isect_wald
#include "kd_traverse.h"
#define BVH_TRAVERSE_INTERSECT isect_wald
#include "bvh_traverse.h"

NOINLINE int isect_wald(const GrugWaldTriangle* w, const float o[3], const float d[3], float t_lo,
                        float t_hi, float* t_best) {
  return wald_intersect(w, o, d, t_lo, t_hi, t_best);
}

NOINLINE static int trav_clip(const float o[3], const float d[3], const float inv_d[3],
                              const float lo[3], const float hi[3], float* t0, float* t1) {
  return kd_clip_box(o, d, inv_d, lo, hi, t0, t1);
}

NOINLINE static int trav_kd(const GrugKdNode* nodes, const uint32_t* indices,
                            const GrugWaldTriangle* tris, uint32_t root, const float o[3],
                            const float d[3], const float inv_d[3], float t0, float t1, float t_lo,
                            float t_hi, GrugHit* hit, KdTraverseCounts* c) {
  return kd_traverse(nodes, indices, tris, root, o, d, inv_d, t0, t1, t_lo, t_hi, hit, c);
}

NOINLINE static int trav_bvh(const GrugBvhNode* nodes, const uint32_t* indices,
                             const GrugWaldTriangle* tris, uint32_t root, const float o[3],
                             const float d[3], const float inv_d[3], float t_lo, float t_hi,
                             GrugHit* hit, KdTraverseCounts* c) {
  return bvh_traverse(nodes, indices, tris, root, o, d, inv_d, t_lo, t_hi, hit, c);
}

/* Algorithm 1 after the scene-box clip: from tmin, until tmin reaches tabsmax (at least one
   step, for a ray that meets the box in one point), grug.trav names the group at
   tmin, its box gives tmax (the group record's far faces and an exact slab exit,
   grug_ray_exit), the group's subtree is traversed over [tmin, tmax], and on a miss
   tmin <- tmax. This function is the GrUG software part: the loop, the box reads and tmax. */
NOINLINE static int grugsw_traverse(const GrugBootDescriptor* bd, const float o[3],
                                    const float d[3], const float inv_d[3], float tmin,
                                    float tabsmax, GrugHit* hit, KdTraverseCounts* c,
                                    uint32_t* groups) {
  const GrugKdNode* nodes = (const GrugKdNode*)bd->grug_nodes.base;
  const uint32_t* indices = (const uint32_t*)bd->grug_indices.base;
  const GrugWaldTriangle* tris = (const GrugWaldTriangle*)bd->triangles.base;
  GrugRay ray;
  grug_ray_init(&ray, o, d, inv_d);
  grug_set_origin(o[0], o[1], o[2]);
  grug_set_direction(d[0], d[1], d[2]);
  uint32_t n = 0;
  int found = 0;
  /* At least one step: a ray that meets the scene box in one point (a flat scene, a box edge)
     can still hit a triangle there. */
  do {
    const uint32_t address = grug_trav(tmin);
    if (address == GRUG_INSN_NO_GROUP)
      break; /* the unit could not answer (disabled, NaN/inf, bus error): ERROR says why */
    const GrugGroup* group = (const GrugGroup*)address;
    const float tmax = grug_ray_exit(&ray, group, tmin);
    ++n;
    if (group->tri_count > 0 &&
        trav_kd(nodes, indices, tris, group->root, o, d, inv_d, tmin, tmax, tmin, tmax, hit, c)) {
      found = 1;
      break;
    }
    tmin = tmax;
  } while (tmin < tabsmax);
  *groups = n;
  return found;
}

/* The same loop over groups whose subtrees are BVHs (GRUG_RUN_KERNEL_GRUG_BVH). A function of
   its own, not grugsw_traverse with a flag: a shared always-inlined body made GCC emit 44 % more
   GrUG-software instructions for the paper's kernel. */
NOINLINE static int grugsw_traverse_bvh(const GrugBootDescriptor* bd, const float o[3],
                                        const float d[3], const float inv_d[3], float tmin,
                                        float tabsmax, GrugHit* hit, KdTraverseCounts* c,
                                        uint32_t* groups) {
  const GrugBvhNode* nodes = (const GrugBvhNode*)bd->grug_nodes.base;
  const uint32_t* indices = (const uint32_t*)bd->grug_indices.base;
  const GrugWaldTriangle* tris = (const GrugWaldTriangle*)bd->triangles.base;
  GrugRay ray;
  grug_ray_init(&ray, o, d, inv_d);
  grug_set_origin(o[0], o[1], o[2]);
  grug_set_direction(d[0], d[1], d[2]);
  uint32_t n = 0;
  int found = 0;
  do {
    const uint32_t address = grug_trav(tmin);
    if (address == GRUG_INSN_NO_GROUP)
      break;
    const GrugGroup* group = (const GrugGroup*)address;
    const float tmax = grug_ray_exit(&ray, group, tmin);
    ++n;
    if (group->tri_count > 0 &&
        trav_bvh(nodes, indices, tris, group->root, o, d, inv_d, tmin, tmax, hit, c)) {
      found = 1;
      break;
    }
    tmin = tmax;
  } while (tmin < tabsmax);
  *groups = n;
  return found;
}

/* The pixel this thread traces: its id, or its entry of the ray list. */
static uint32_t frame_pixel(const GrugBootDescriptor* bd) {
  const uint32_t t = simt_thread_id();
  return bd->ray_list.base ? ((const uint32_t*)bd->ray_list.base)[t] : t;
}

/* The primary ray of pixel (x, y), evaluated exactly as scene::Camera::primary_ray
   (grug_layout.h: ((corner + fx * du) + fy * dv) per component, no fused operation). */
static void raygen(const GrugBootDescriptor* bd, uint32_t x, uint32_t y, float o[3], float d[3]) {
  const float fx = (float)x + 0.5f;
  const float fy = (float)y + 0.5f;
  for (int k = 0; k < 3; ++k) {
    o[k] = bd->cam_origin[k];
    const float a = bd->cam_corner[k] + fx * bd->cam_du[k];
    d[k] = a + fy * bd->cam_dv[k];
  }
}

/* Headlight shading: |cos| between the hit triangle's normal and the ray, a dark vertical
   gradient on a miss; grey, gamma 2 (a square root), as RGBA8 0xAABBGGRR. */
static uint32_t shade(const GrugBootDescriptor* bd, const GrugHit* hit, const float d[3],
                      uint32_t y) {
  float v;
  if (hit->tri_id != GRUG_NO_HIT) {
    /* Wald's record keeps the normal divided by its k component: n[k] = 1, n_u, n_v. */
    const GrugWaldTriangle* w = &((const GrugWaldTriangle*)bd->triangles.base)[hit->tri_id];
    const uint32_t k = w->k;
    const uint32_t u = k == 2u ? 0u : k + 1u;
    const uint32_t vv = k == 0u ? 2u : k - 1u;
    const float nd = d[k] + w->n_u * d[u] + w->n_v * d[vv];
    const float nn = 1.0f + w->n_u * w->n_u + w->n_v * w->n_v;
    const float dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const float c = __builtin_fabsf(nd) / __builtin_sqrtf(nn * dd);
    v = 0.08f + 0.62f * (c < 1.0f ? c : 1.0f);
  } else {
    v = 0.05f + 0.10f * (float)y / (float)bd->image_height;
  }
  const uint32_t g = (uint32_t)(255.0f * __builtin_sqrtf(v) + 0.5f);
  return 0xFF000000u | g << 16 | g << 8 | g;
}

static void write_results(const GrugBootDescriptor* bd, uint32_t pixel, const GrugHit* hit,
                          const KdTraverseCounts* c, uint32_t groups, const float d[3],
                          uint32_t y) {
  ((GrugHit*)bd->framebuffer.base)[pixel] = *hit;
  GrugRayStats* rs = &((GrugRayStats*)bd->ray_stats.base)[pixel];
  rs->inner_steps = c->inner_steps;
  rs->leaves = c->leaves;
  rs->tests = c->tests;
  rs->groups = groups;
  ((uint32_t*)bd->image.base)[pixel] = shade(bd, hit, d, y);
}

SIMT_KERNEL(frame_kdtree);
void frame_kdtree(void* arg) {
  const GrugBootDescriptor* bd = (const GrugBootDescriptor*)arg;
  const uint32_t pixel = frame_pixel(bd);
  const uint32_t x = pixel % bd->image_width;
  const uint32_t y = pixel / bd->image_width;
  float o[3], d[3], inv_d[3];
  raygen(bd, x, y, o, d);
  grug_inverse(d, inv_d);
  GrugHit hit = {__builtin_inff(), GRUG_NO_HIT};
  KdTraverseCounts c = {0, 0, 0};
  float t0, t1;
  if (trav_clip(o, d, inv_d, bd->scene_lo, bd->scene_hi, &t0, &t1))
    trav_kd((const GrugKdNode*)bd->kd_nodes.base, (const uint32_t*)bd->kd_indices.base,
            (const GrugWaldTriangle*)bd->triangles.base, bd->kd_root, o, d, inv_d, t0, t1, 0.0f,
            __builtin_inff(), &hit, &c);
  write_results(bd, pixel, &hit, &c, 0, d, y);
}

SIMT_KERNEL(frame_grug);
void frame_grug(void* arg) {
  const GrugBootDescriptor* bd = (const GrugBootDescriptor*)arg;
  const uint32_t pixel = frame_pixel(bd);
  const uint32_t x = pixel % bd->image_width;
  const uint32_t y = pixel / bd->image_width;
  float o[3], d[3], inv_d[3];
  raygen(bd, x, y, o, d);
  grug_inverse(d, inv_d);
  GrugHit hit = {__builtin_inff(), GRUG_NO_HIT};
  KdTraverseCounts c = {0, 0, 0};
  uint32_t groups = 0;
  float tmin, tabsmax;
  /* The scene-box clip is the kd-tree kernel's, counted in the same group (traversal). */
  if (trav_clip(o, d, inv_d, bd->scene_lo, bd->scene_hi, &tmin, &tabsmax))
    grugsw_traverse(bd, o, d, inv_d, tmin, tabsmax, &hit, &c, &groups);
  write_results(bd, pixel, &hit, &c, groups, d, y);
}

SIMT_KERNEL(frame_bvh);
void frame_bvh(void* arg) {
  const GrugBootDescriptor* bd = (const GrugBootDescriptor*)arg;
  const uint32_t pixel = frame_pixel(bd);
  const uint32_t x = pixel % bd->image_width;
  const uint32_t y = pixel / bd->image_width;
  float o[3], d[3], inv_d[3];
  raygen(bd, x, y, o, d);
  grug_inverse(d, inv_d);
  GrugHit hit = {__builtin_inff(), GRUG_NO_HIT};
  KdTraverseCounts c = {0, 0, 0};
  float t0, t1;
  /* The scene-box clip only culls: the root's box bounds the BVH's own tests. */
  if (trav_clip(o, d, inv_d, bd->scene_lo, bd->scene_hi, &t0, &t1))
    trav_bvh((const GrugBvhNode*)bd->bvh_nodes.base, (const uint32_t*)bd->bvh_indices.base,
             (const GrugWaldTriangle*)bd->triangles.base, bd->bvh_root, o, d, inv_d, 0.0f,
             __builtin_inff(), &hit, &c);
  write_results(bd, pixel, &hit, &c, 0, d, y);
}

SIMT_KERNEL(frame_grug_bvh);
void frame_grug_bvh(void* arg) {
  const GrugBootDescriptor* bd = (const GrugBootDescriptor*)arg;
  const uint32_t pixel = frame_pixel(bd);
  const uint32_t x = pixel % bd->image_width;
  const uint32_t y = pixel / bd->image_width;
  float o[3], d[3], inv_d[3];
  raygen(bd, x, y, o, d);
  grug_inverse(d, inv_d);
  GrugHit hit = {__builtin_inff(), GRUG_NO_HIT};
  KdTraverseCounts c = {0, 0, 0};
  uint32_t groups = 0;
  float tmin, tabsmax;
  if (trav_clip(o, d, inv_d, bd->scene_lo, bd->scene_hi, &tmin, &tabsmax))
    grugsw_traverse_bvh(bd, o, d, inv_d, tmin, tabsmax, &hit, &c, &groups);
  write_results(bd, pixel, &hit, &c, groups, d, y);
}

/* ---- Secondary rays (docs/frame.md, "Secondary rays") ---- */

/* Whether the ray (o, d) hits a triangle with t in [t_lo, t_hi], by the kd-tree from the root
   (kd_occluded, any hit) over the scene box's interval cut to the range. */
NOINLINE static int trav_occluded_kd(const GrugBootDescriptor* bd, const float o[3],
                                     const float d[3], const float inv_d[3], float t_lo, float t_hi,
                                     KdTraverseCounts* c) {
  float t0, t1;
  if (!trav_clip(o, d, inv_d, bd->scene_lo, bd->scene_hi, &t0, &t1))
    return 0;
  if (t0 < t_lo)
    t0 = t_lo;
  if (t1 > t_hi)
    t1 = t_hi;
  if (!(t0 <= t1))
    return 0;
  return kd_occluded((const GrugKdNode*)bd->kd_nodes.base, (const uint32_t*)bd->kd_indices.base,
                     (const GrugWaldTriangle*)bd->triangles.base, bd->kd_root, o, d, inv_d, t0, t1,
                     t_lo, t_hi, c);
}

/* The same by the baseline BVH (bvh_occluded) of a ray that meets the scene box. */
NOINLINE static int trav_occluded_bvh(const GrugBootDescriptor* bd, const float o[3],
                                      const float d[3], const float inv_d[3], float t_lo,
                                      float t_hi, KdTraverseCounts* c) {
  float t0, t1;
  if (!trav_clip(o, d, inv_d, bd->scene_lo, bd->scene_hi, &t0, &t1))
    return 0;
  return bvh_occluded((const GrugBvhNode*)bd->bvh_nodes.base, (const uint32_t*)bd->bvh_indices.base,
                      (const GrugWaldTriangle*)bd->triangles.base, bd->bvh_root, o, d, inv_d, t_lo,
                      t_hi, c);
}

/* The same through the GrUG loop: from max(the box entry, t_lo), group after group along the
   ray, each group's subtree (kd, or BVH with `bvh`) asked for any hit over its interval cut
   to t_hi, until one holds an occluder or the ray leaves the box or passes t_hi. */
NOINLINE static int grugsw_occluded(const GrugBootDescriptor* bd, const float o[3],
                                    const float d[3], const float inv_d[3], float t_lo, float t_hi,
                                    KdTraverseCounts* c, uint32_t* groups, int bvh) {
  float t_enter, tabsmax;
  if (!trav_clip(o, d, inv_d, bd->scene_lo, bd->scene_hi, &t_enter, &tabsmax))
    return 0;
  float tmin = t_enter < t_lo ? t_lo : t_enter;
  if (!(tmin <= tabsmax && tmin <= t_hi))
    return 0;
  const GrugKdNode* nodes = (const GrugKdNode*)bd->grug_nodes.base;
  const GrugBvhNode* bvh_nodes = (const GrugBvhNode*)bd->grug_nodes.base;
  const uint32_t* indices = (const uint32_t*)bd->grug_indices.base;
  const GrugWaldTriangle* tris = (const GrugWaldTriangle*)bd->triangles.base;
  GrugRay ray;
  grug_ray_init(&ray, o, d, inv_d);
  grug_set_origin(o[0], o[1], o[2]);
  grug_set_direction(d[0], d[1], d[2]);
  uint32_t n = 0;
  int occluded = 0;
  do {
    const uint32_t address = grug_trav(tmin);
    if (address == GRUG_INSN_NO_GROUP)
      break;
    const GrugGroup* group = (const GrugGroup*)address;
    const float tmax = grug_ray_exit(&ray, group, tmin);
    ++n;
    const float t_end = tmax < t_hi ? tmax : t_hi;
    if (group->tri_count > 0 &&
        (bvh ? bvh_occluded(bvh_nodes, indices, tris, group->root, o, d, inv_d, tmin, t_end, c)
             : kd_occluded(nodes, indices, tris, group->root, o, d, inv_d, tmin, t_end, tmin, t_end,
                           c))) {
      occluded = 1;
      break;
    }
    tmin = tmax;
  } while (tmin < tabsmax && tmin <= t_hi);
  *groups = n;
  return occluded;
}

/* One secondary ray from p in direction dir (unit) over [tnear, t_hi] by the frame's structure
   (`kernel`, GRUG_RUN_KERNEL_*): occluded or not, and its work. */
static void secondary_ray(const GrugBootDescriptor* bd, uint32_t kernel, const float p[3],
                          const float dir[3], float tnear, float t_hi, GrugHit* out,
                          GrugRayStats* st) {
  float inv_d[3];
  grug_inverse(dir, inv_d);
  KdTraverseCounts c = {0, 0, 0};
  uint32_t groups = 0;
  int occluded;
  if (kernel == GRUG_RUN_KERNEL_KDTREE)
    occluded = trav_occluded_kd(bd, p, dir, inv_d, tnear, t_hi, &c);
  else if (kernel == GRUG_RUN_KERNEL_BVH)
    occluded = trav_occluded_bvh(bd, p, dir, inv_d, tnear, t_hi, &c);
  else
    occluded = grugsw_occluded(bd, p, dir, inv_d, tnear, t_hi, &c, &groups,
                               kernel == GRUG_RUN_KERNEL_GRUG_BVH);
  out->t = occluded ? 0.0f : __builtin_inff();
  out->tri_id = occluded ? GRUG_OCCLUDED : GRUG_NO_HIT;
  st->inner_steps = c.inner_steps;
  st->leaves = c.leaves;
  st->tests = c.tests;
  st->groups = groups;
}

/* Diffuse shading from the secondary rays: the light's cosine where the shadow ray reached it
   (the headlight's without shadow rays), scaled by the unoccluded fraction of the AO rays. */
static uint32_t shade_secondary(float lit, float ao) {
  const float v = ao * (0.06f + 0.64f * lit);
  const uint32_t g = (uint32_t)(255.0f * __builtin_sqrtf(v) + 0.5f);
  return 0xFF000000u | g << 16 | g << 8 | g;
}

/* The second pass: this thread's pixel's secondary rays (none when its primary ray missed),
   then its shaded pixel. */
static void frame_secondary(const GrugBootDescriptor* bd, uint32_t kernel) {
  const GrugSecondary* sec = (const GrugSecondary*)bd->secondary.base;
  const uint32_t pixel = frame_pixel(bd);
  const uint32_t per = sec->shadow_rays + sec->ao_rays;
  GrugHit* out = &((GrugHit*)sec->hits.base)[pixel * per];
  GrugRayStats* st = &((GrugRayStats*)sec->ray_stats.base)[pixel * per];
  const GrugHit primary = ((const GrugHit*)bd->framebuffer.base)[pixel];
  const GrugRayStats none = {0, 0, 0, 0};
  if (primary.tri_id == GRUG_NO_HIT) {
    for (uint32_t j = 0; j < per; ++j) {
      out[j].t = 0.0f;
      out[j].tri_id = GRUG_NOT_TRACED;
      st[j] = none;
    }
    return;
  }
  const uint32_t x = pixel % bd->image_width;
  const uint32_t y = pixel / bd->image_width;
  float o[3], d[3], p[3], n[3], dir[3];
  raygen(bd, x, y, o, d);
  grug_sec_hit_point(o, d, primary.t, p);
  const GrugWaldTriangle* w = &((const GrugWaldTriangle*)bd->triangles.base)[primary.tri_id];
  grug_sec_normal(w, d, n);
  float lit;
  uint32_t j = 0;
  if (sec->shadow_rays) {
    float t_light;
    lit = 0.0f;
    if (grug_sec_shadow_ray(p, n, sec->light, dir, &t_light)) {
      secondary_ray(bd, kernel, p, dir, sec->tnear, t_light, &out[0], &st[0]);
      if (out[0].tri_id == GRUG_NO_HIT)
        lit = n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2];
    } else {
      out[0].t = 0.0f;
      out[0].tri_id = GRUG_NOT_TRACED;
      st[0] = none;
    }
    j = 1;
  } else { /* the headlight: the normal's cosine with the primary ray */
    const float dd = __builtin_sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    lit = -(n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) / dd;
  }
  uint32_t open = 0;
  for (uint32_t k = 0; k < sec->ao_rays; ++k, ++j) {
    grug_sec_ao_dir(n, sec->ao_seed, pixel, k, dir);
    secondary_ray(bd, kernel, p, dir, sec->tnear, sec->ao_distance, &out[j], &st[j]);
    open += out[j].tri_id == GRUG_NO_HIT;
  }
  const float ao = sec->ao_rays ? (float)open / (float)sec->ao_rays : 1.0f;
  ((uint32_t*)bd->image.base)[pixel] = shade_secondary(lit, ao);
}

SIMT_KERNEL(frame_secondary_pass);
void frame_secondary_pass(void* arg) {
  const GrugBootDescriptor* bd = (const GrugBootDescriptor*)arg;
  frame_secondary(bd, bd->run_kernel);
}
