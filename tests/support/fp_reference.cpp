#include "tests/support/fp_reference.h"

#include "tests/support/qemu.h"

#include <fmt/format.h>

#include <map>
#include <utility>

namespace test {

namespace {

const char* const OP_NAMES[FPV_OPS] = {
    "fadd.s",   "fsub.s",   "fmul.s",    "fdiv.s",   "fsqrt.s",   "fmadd.s",  "fmsub.s", "fnmsub.s",
    "fnmadd.s", "fcvt.w.s", "fcvt.wu.s", "fcvt.s.w", "fcvt.s.wu", "fmin.s",   "fmax.s",  "fsgnj.s",
    "fsgnjn.s", "fsgnjx.s", "feq.s",     "flt.s",    "fle.s",     "fclass.s", "mul",     "mulh",
    "mulhsu",   "mulhu",    "div",       "divu",     "rem",       "remu"};
const char* const MODE_NAMES[5] = {"rne", "rtz", "rdn", "rup", "rmm"};

std::string variant_name(uint32_t group) {
  const uint32_t op = fpv_group_op(group), v = fpv_group_variant(group);
  if (op >= FPV_RM_OPS)
    return OP_NAMES[op];
  if (v < 5)
    return fmt::format("{} {} (frm {})", OP_NAMES[op], MODE_NAMES[v],
                       MODE_NAMES[fpv_variant_frm(v)]);
  return fmt::format("{} dyn (frm {})", OP_NAMES[op], MODE_NAMES[fpv_variant_frm(v)]);
}

std::string flag_names(uint32_t f) {
  static const char* const NAMES[5] = {"NX", "UF", "OF", "DZ", "NV"};
  std::string s;
  for (unsigned b = 5; b-- > 0;)
    if (f & (1u << b))
      s += s.empty() ? NAMES[b] : std::string("|") + NAMES[b];
  if (f >> 5)
    s += fmt::format("{}{:#x}", s.empty() ? "" : "|", f & ~0x1fu);
  return s.empty() ? "-" : s;
}

} // namespace

std::vector<FpvRecord> fp_reference_records() {
  return qemu_records<FpvRecord>("fp_vectors_linux", FPV_RECORDS);
}

std::string describe_fp_vector(uint32_t group, uint32_t vector) {
  const uint32_t op = fpv_group_op(group);
  const unsigned operands = fpv_op_kind(op) == FPV_F3                                ? 3
                            : fpv_op_kind(op) == FPV_F2 || fpv_op_kind(op) == FPV_X2 ? 2
                                                                                     : 1;
  std::string s = fmt::format("{} vector {}:", variant_name(group), vector);
  for (uint32_t k = 0; k < operands; ++k)
    s += fmt::format(" {:#010x}", fpv_operand(op, vector, k));
  return s;
}

std::string compare_fp_records(const std::vector<FpvRecord>& reference,
                               const std::vector<FpvRecord>& got, const std::string& who,
                               unsigned max_lines) {
  if (got.size() != reference.size())
    return fmt::format("{}: {} records, the reference has {}", who, got.size(), reference.size());
  std::map<uint32_t, uint32_t> per_group;
  std::string lines;
  uint64_t total = 0;
  for (uint32_t g = 0; g < FPV_GROUPS; ++g)
    for (uint32_t i = 0; i < FPV_N; ++i) {
      const FpvRecord& r = reference[size_t{g} * FPV_N + i];
      const FpvRecord& x = got[size_t{g} * FPV_N + i];
      if (r.result == x.result && r.flags == x.flags)
        continue;
      ++per_group[g];
      if (total++ < max_lines)
        lines +=
            fmt::format("  {}: reference {:#010x} {}, {} {:#010x} {}\n", describe_fp_vector(g, i),
                        r.result, flag_names(r.flags), who, x.result, flag_names(x.flags));
    }
  if (!total)
    return {};
  std::string s = fmt::format("{}: {} of {} records differ from the QEMU reference\n", who, total,
                              reference.size());
  for (const auto& [g, n] : per_group)
    s += fmt::format("  {}: {} of {}\n", variant_name(g), n, FPV_N);
  return s + lines;
}

} // namespace test
