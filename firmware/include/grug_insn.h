/* The GrUG custom instructions (RISC-V custom-0 opcode space) and the arithmetic a kernel
   needs to stay bit-consistent with the unit. Documented in docs/isa.md, "GrUG instruction".

   Per ray, outside the traversal loop:
       grug_set_origin(ox, oy, oz);      grug.seto  -- R4, writes the hart's ray origin
       grug_set_direction(dx, dy, dz);   grug.setd  -- R4, writes the hart's ray direction
   Per traversal iteration, one instruction:
       group = grug_trav(tmin);          grug.trav  -- R, rd <- address of the GrUG group
                                                       containing o + tmin * d

   C and C++ both include this file (fixed-width types, static inline, no FMA contraction:
   build with -ffp-contract=off); the .insn wrappers exist only when compiling for RISC-V,
   the encodings and the arithmetic helpers everywhere (the models and tests use them). */
#ifndef GRUG_INSN_H
#define GRUG_INSN_H

#include <stdint.h>

/* ---- Encoding (single source for the decoder's match/mask table) ---- */
#define GRUG_INSN_OPCODE 0x0Bu     /* custom-0 */
#define GRUG_INSN_FUNCT3_TRAV 0u   /* R-type, funct7 = 0, rs2 = 0 */
#define GRUG_INSN_FUNCT3_SETRAY 1u /* R4-type, rd = 0, funct2 selects the vector */
#define GRUG_INSN_FUNCT2_ORIGIN 0u
#define GRUG_INSN_FUNCT2_DIRECTION 1u

/* grug.trav rd, fs1        : 0000000 00000 fs1 000 rd 0001011 (match 0x0000000B) */
#define GRUG_INSN_TRAV_MATCH (GRUG_INSN_OPCODE | (GRUG_INSN_FUNCT3_TRAV << 12))
#define GRUG_INSN_TRAV_MASK 0xFFF0707Fu /* funct7, rs2, funct3, opcode */
/* grug.seto fs1, fs2, fs3  : fs3 00 fs2 fs1 001 00000 0001011 (match 0x0000100B) */
#define GRUG_INSN_SETO_MATCH                                                                       \
  (GRUG_INSN_OPCODE | (GRUG_INSN_FUNCT3_SETRAY << 12) | (GRUG_INSN_FUNCT2_ORIGIN << 25))
#define GRUG_INSN_SETO_MASK 0x06007FFFu /* funct2, funct3, rd, opcode */
/* grug.setd fs1, fs2, fs3  : fs3 01 fs2 fs1 001 00000 0001011 (match 0x0200100B) */
#define GRUG_INSN_SETD_MATCH                                                                       \
  (GRUG_INSN_OPCODE | (GRUG_INSN_FUNCT3_SETRAY << 12) | (GRUG_INSN_FUNCT2_DIRECTION << 25))
#define GRUG_INSN_SETD_MASK 0x06007FFFu

/* Latency of grug.trav on a hash-cache hit, in unit cycles: projection (2) + hash (5) + the
   cache's hit latency (a config key); a miss adds the line fetch over the bus. */
#define GRUG_INSN_PROJECTION_CYCLES 2u
#define GRUG_INSN_HASH_CYCLES 5u

/* grug.trav's result for a lane the unit cannot answer: unit not enabled, a NaN or infinite
   projected coordinate (ERROR.NAN_INF), or a bus error on the hash-table fetch
   (ERROR.BUS_ERROR). A kernel treats it as "the ray leaves the scene". A finite coordinate
   outside [-1, 1] still returns a group, the edge cell's (ERROR.RANGE). */
#define GRUG_INSN_NO_GROUP 0u

#if defined(__riscv)
/* Sets this hart's ray origin (three single-precision values in f registers). */
static inline void grug_set_origin(float ox, float oy, float oz) {
  __asm__ volatile(".insn r4 CUSTOM_0, %3, %4, x0, %0, %1, %2"
                   :
                   : "f"(ox), "f"(oy), "f"(oz), "i"(GRUG_INSN_FUNCT3_SETRAY),
                     "i"(GRUG_INSN_FUNCT2_ORIGIN));
}

/* Sets this hart's ray direction. */
static inline void grug_set_direction(float dx, float dy, float dz) {
  __asm__ volatile(".insn r4 CUSTOM_0, %3, %4, x0, %0, %1, %2"
                   :
                   : "f"(dx), "f"(dy), "f"(dz), "i"(GRUG_INSN_FUNCT3_SETRAY),
                     "i"(GRUG_INSN_FUNCT2_DIRECTION));
}

/* Address of the GrUG group containing origin + tmin * direction (fused, see grug_project),
   or GRUG_INSN_NO_GROUP. Volatile: it reads the ray set by grug_set_origin/direction. */
static inline uint32_t grug_trav(float tmin) {
  uint32_t group;
  __asm__ volatile(".insn r CUSTOM_0, %2, 0, %0, %1, x0"
                   : "=r"(group)
                   : "f"(tmin), "i"(GRUG_INSN_FUNCT3_TRAV));
  return group;
}
#endif

/* ---- Arithmetic shared with the unit ---- */

/* The unit's projection of one axis: o + t * d with ONE rounding (fused multiply-add, fmadd.s
   on RV32F), bit-identical to grug::project_axis in the model. */
static inline float grug_project(float o, float d, float t) {
  return __builtin_fmaf(d, t, o);
}

/* The traversal arithmetic built on grug_project (scene clip, tmax from the group box, the
   progress rule) is in firmware/include/grug_traverse.h. */

#endif
