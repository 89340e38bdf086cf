#pragma once

// The GrUG projection stage (paper section IV.A, Fig. 3): p = o + tmin * d per axis, three
// floating-point multiply-accumulators, pipeline depth 2, one ray per cycle per lane.
//
// The multiply-accumulate is FUSED: p = fma(d, tmin, o), one rounding (IEEE-754
// fusedMultiplyAdd, round to nearest even), as a hardware MAC does and as RISC-V fmadd.s does.
// The firmware computes the same value with grug_project() from firmware/include/grug_insn.h
// (__builtin_fmaf, i.e. fmadd.s), so a kernel can predict bit-exactly which point the unit
// hashes for a given tmin; firmware/include/grug_traverse.h builds the traversal rule
// (exact tmax, guaranteed progress) on it (docs/isa.md, "GrUG traversal rule").

#include <array>
#include <cmath>

namespace grug {

/// Depth of the projection stage in cycles (paper Table I).
constexpr unsigned PROJECTION_PIPELINE_DEPTH = 2;

/// One axis: o + t * d with a single rounding.
inline float project_axis(float o, float d, float t) {
  return std::fma(d, t, o);
}

/// The three multiply-accumulators: the point o + t * d.
inline std::array<float, 3> project(const std::array<float, 3>& o, const std::array<float, 3>& d,
                                    float t) {
  return {project_axis(o[0], d[0], t), project_axis(o[1], d[1], t), project_axis(o[2], d[2], t)};
}

} // namespace grug
