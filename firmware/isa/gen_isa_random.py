#!/usr/bin/env python3
"""Writes the random instruction bodies of the ISA differential test (firmware/isa/isa_random.h).

Each body is a function isa_random_body_<k>(const uint32_t* init, IsaRandomState* out): it saves
the callee-saved registers, clears fcsr, loads every usable x and f register from init (x[32]
then f[32]), runs BODY_INSNS random RV32IMF + Zicsr instructions, and stores the registers,
fcsr and (by the instructions themselves) the scratch words into *out. The instructions are
drawn so that they cannot trap: loads and stores aligned inside out->scratch (base s0), jumps
and branches forward only (1 to 8 instructions ahead, never between a computed jump and the
instructions computing its target), frm written only with valid modes. The bodies are in
section .isa_random, which every image that runs them places at one address
(GRUG_ISA_RANDOM_LINK), so auipc and the links of jal and jalr are the same everywhere.
Reserved: sp, gp, tp, s0 (the scratch base) and a0 (out); every other register, x0 included,
may be a destination.

Usage: gen_isa_random.py SEED OUT.S
"""

import random
import sys

BODIES = 4  # isa_random.h: ISA_RANDOM_BODIES
BODY_INSNS = 1500
SCRATCH_WORDS = 64  # isa_random.h: ISA_RANDOM_SCRATCH_WORDS
X_OFF, F_OFF, FCSR_OFF, SCRATCH_OFF = 0, 128, 256, 264  # IsaRandomState's layout
INIT_F_OFF = 128  # init: x[32], then f[32]
FRAME = 112

RESERVED = {2, 3, 4, 8, 10}
XREGS = [r for r in range(32) if r not in RESERVED]
CALLEE_X = [1, 8, 9] + list(range(18, 28))  # ra, s0-s11
CALLEE_F = [8, 9] + list(range(18, 28))  # fs0-fs11
MODES = ["rne", "rtz", "rdn", "rup", "rmm", "dyn"]


def imm12(rng):
    return rng.choice([-2048, 2047, 0, -1, 1, rng.randint(-2048, 2047), rng.randint(-16, 16)])


def x(rng):
    """A usable register; x0 now and then (a destination that stays 0, a source that reads 0)."""
    return 0 if rng.random() < 0.05 else rng.choice([r for r in XREGS if r != 0])


def f(rng):
    return rng.randrange(32)


def group(rng, late):
    """One random instruction as a string, ("to", text with {t}, distance, link) for a jump to
    a label at least `distance` slots ahead, or ("jalr", base, step, src, link, distance) for
    the JALR_SLOTS instructions of a computed jump (resolve()).
    Linking jumps and computed jumps only when `late` (the last tenth of the body): the SIMT
    cluster's control-flow graph takes a linking jump for a call that returns to pc + 4 and a
    computed jump that is no jump table for a return, so lanes apart at a branch whose paths
    such a jump separates reconverge only at the function's return (docs/simt.md,
    "Reconvergence"): correct, but they would stay apart for the rest of the body."""
    kind = rng.choices(
        ["alui", "shifti", "lui", "auipc", "alu", "m", "load", "store", "fload", "fstore",
         "farith", "ffma", "fsimple", "fcvt", "fcmp", "csr", "branch", "jump", "call", "jalr"],
        weights=[10, 4, 2, 1, 10, 6, 6, 4, 3, 2, 10, 4, 5, 5, 3, 2, 7, 1]
        + ([8, 8] if late else [0, 0]))[0]
    if kind in ("branch", "jump", "call"):
        if kind == "jump":
            text = "jal x0, {t}"
        elif kind == "call":  # a forward jal that links (the link is pc + 4: the same in QEMU)
            text = "jal x{link}, {t}"
        else:
            op = rng.choice(["beq", "bne", "blt", "bge", "bltu", "bgeu"])
            text = f"{op} x{x(rng)}, x{x(rng)}, {{t}}"
        return ("to", text, rng.randint(1, 8), x(rng))
    if kind == "jalr":
        base = rng.choice([r for r in XREGS if r != 0])
        step = rng.choice([r for r in XREGS if r not in (0, base)])
        src, link = x(rng), x(rng)
        return ("jalr", base, step, src, link, rng.randint(1, 8))
    return single(rng, kind)


# auipc base, 0; andi step, src, 4; add base, base, step; jalr link, off(base): a computed
# jump that lands on one of two instructions depending on the lane's data.
JALR_SLOTS = 4


def slots_of(item):
    return JALR_SLOTS if isinstance(item, tuple) and item[0] == "jalr" else 1


def single(rng, kind):
    """One instruction of a kind that falls through."""
    if kind == "alui":
        op = rng.choice(["addi", "slti", "sltiu", "xori", "ori", "andi"])
        return f"{op} x{x(rng)}, x{x(rng)}, {imm12(rng)}"
    if kind == "shifti":
        op = rng.choice(["slli", "srli", "srai"])
        return f"{op} x{x(rng)}, x{x(rng)}, {rng.choice([0, 1, 31, rng.randrange(32)])}"
    if kind == "lui":
        return f"lui x{x(rng)}, {rng.choice([0, 0xfffff, 0x80000, rng.randrange(1 << 20)])}"
    if kind == "auipc":
        return f"auipc x{x(rng)}, {rng.choice([0, 0xfffff, 0x80000, rng.randrange(1 << 20)])}"
    if kind == "alu":
        op = rng.choice(["add", "sub", "sll", "slt", "sltu", "xor", "srl", "sra", "or", "and"])
        return f"{op} x{x(rng)}, x{x(rng)}, x{x(rng)}"
    if kind == "m":
        op = rng.choice(["mul", "mulh", "mulhsu", "mulhu", "div", "divu", "rem", "remu"])
        return f"{op} x{x(rng)}, x{x(rng)}, x{x(rng)}"
    if kind == "load":
        op, size = rng.choice([("lb", 1), ("lbu", 1), ("lh", 2), ("lhu", 2), ("lw", 4)])
        off = rng.randrange(SCRATCH_WORDS * 4 // size) * size
        return f"{op} x{x(rng)}, {off}(s0)"
    if kind == "store":
        op, size = rng.choice([("sb", 1), ("sh", 2), ("sw", 4)])
        off = rng.randrange(SCRATCH_WORDS * 4 // size) * size
        return f"{op} x{x(rng)}, {off}(s0)"
    if kind == "fload":
        return f"flw f{f(rng)}, {rng.randrange(SCRATCH_WORDS) * 4}(s0)"
    if kind == "fstore":
        return f"fsw f{f(rng)}, {rng.randrange(SCRATCH_WORDS) * 4}(s0)"
    if kind == "farith":
        op = rng.choice(["fadd.s", "fsub.s", "fmul.s", "fdiv.s", "fsqrt.s"])
        srcs = f"f{f(rng)}" if op == "fsqrt.s" else f"f{f(rng)}, f{f(rng)}"
        return f"{op} f{f(rng)}, {srcs}, {rng.choice(MODES)}"
    if kind == "ffma":
        op = rng.choice(["fmadd.s", "fmsub.s", "fnmsub.s", "fnmadd.s"])
        return f"{op} f{f(rng)}, f{f(rng)}, f{f(rng)}, f{f(rng)}, {rng.choice(MODES)}"
    if kind == "fsimple":
        op = rng.choice(["fmin.s", "fmax.s", "fsgnj.s", "fsgnjn.s", "fsgnjx.s"])
        return f"{op} f{f(rng)}, f{f(rng)}, f{f(rng)}"
    if kind == "fcvt":
        op = rng.choice(["fcvt.w.s", "fcvt.wu.s", "fcvt.s.w", "fcvt.s.wu", "fmv.x.w", "fmv.w.x",
                         "fclass.s"])
        if op in ("fcvt.w.s", "fcvt.wu.s"):
            return f"{op} x{x(rng)}, f{f(rng)}, {rng.choice(MODES)}"
        if op in ("fcvt.s.w", "fcvt.s.wu"):
            return f"{op} f{f(rng)}, x{x(rng)}, {rng.choice(MODES)}"
        if op == "fmv.w.x":
            return f"{op} f{f(rng)}, x{x(rng)}"
        return f"{op} x{x(rng)}, f{f(rng)}"
    if kind == "fcmp":
        op = rng.choice(["feq.s", "flt.s", "fle.s"])
        return f"{op} x{x(rng)}, f{f(rng)}, f{f(rng)}"
    if kind == "csr":
        return rng.choice([
            f"csrrwi x{x(rng)}, frm, {rng.randrange(5)}",
            f"csrrs x{x(rng)}, fflags, x0",
            f"csrrci x{x(rng)}, fflags, {rng.randrange(32)}",
            f"csrrw x{x(rng)}, fflags, x{x(rng)}",
            f"csrrs x{x(rng)}, fcsr, x0",
        ])
    raise ValueError(kind)


def resolve(items, n):
    """The slots' text, with the labels jumped to: every target is the start of an item (never
    between a computed jump and the instructions computing its target) or the end, n."""
    starts, slot = set(), 0
    for item in items:
        starts.add(slot)
        slot += slots_of(item)
    starts.add(n)
    text, labels = [], set()
    for item in items:
        slot = len(text)
        if isinstance(item, str):
            text.append(item)
        elif item[0] == "to":
            t = min(u for u in starts if u >= min(slot + item[2], n))
            labels.add(t)
            text.append(item[1].format(t=f".L{t}", link=item[3]))
        else:
            _, base, step, src, link, distance = item
            jalr = slot + JALR_SLOTS - 1
            # Two landing slots t and t + 4 bytes when both start items, else one (step 0).
            t = min(u for u in starts if u >= min(jalr + distance, n))
            two = [u for u in sorted(starts)
                   if jalr < u <= jalr + 8 and u < n and u + 1 in starts]
            two = [u for u in two if u >= jalr + distance] or two
            if two:
                t = two[0]
            text += [f"auipc x{base}, 0", f"andi x{step}, x{src if two else 0}, 4",
                     f"add x{base}, x{base}, x{step}", f"jalr x{link}, {4 * (t - slot)}(x{base})"]
    return text, labels


def body(rng, k):
    lines = [f"    .globl isa_random_body_{k}", f"    .type isa_random_body_{k}, @function",
             f"isa_random_body_{k}:", f"    addi sp, sp, -{FRAME}"]
    for j, r in enumerate(CALLEE_X):
        lines.append(f"    sw x{r}, {4 * j}(sp)")
    for j, r in enumerate(CALLEE_F):
        lines.append(f"    fsw f{r}, {4 * (len(CALLEE_X) + j)}(sp)")
    lines += ["    csrwi fcsr, 0", "    mv t0, a0", "    mv a0, a1",
              f"    addi s0, a0, {SCRATCH_OFF}"]
    for r in range(32):
        lines.append(f"    flw f{r}, {INIT_F_OFF + 4 * r}(t0)")
    for r in XREGS:
        if r not in (0, 5):
            lines.append(f"    lw x{r}, {4 * r}(t0)")
    lines.append("    lw t0, 20(t0)")
    items, slots = [], 0
    while slots < BODY_INSNS:
        item = group(rng, slots >= BODY_INSNS - BODY_INSNS // 10)
        if slots + slots_of(item) > BODY_INSNS:
            continue
        items.append(item)
        slots += slots_of(item)
    insns, targets = resolve(items, BODY_INSNS)
    for i, insn in enumerate(insns):
        if i in targets:
            lines.append(f".L{i}:")
        lines.append(f"    {insn}")
    lines = [line.replace(".L", f".Lb{k}_") for line in lines]
    lines.append(f".Lb{k}_{BODY_INSNS}:")
    for r in XREGS:
        if r != 0:
            lines.append(f"    sw x{r}, {X_OFF + 4 * r}(a0)")
    for r in range(32):
        lines.append(f"    fsw f{r}, {F_OFF + 4 * r}(a0)")
    lines += ["    csrr t0, fcsr", f"    sw t0, {FCSR_OFF}(a0)", "    csrwi frm, 0"]
    for j, r in enumerate(CALLEE_X):
        lines.append(f"    lw x{r}, {4 * j}(sp)")
    for j, r in enumerate(CALLEE_F):
        lines.append(f"    flw f{r}, {4 * (len(CALLEE_X) + j)}(sp)")
    lines += [f"    addi sp, sp, {FRAME}", "    ret",
              f"    .size isa_random_body_{k}, . - isa_random_body_{k}", ""]
    return lines


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: gen_isa_random.py SEED OUT.S")
    rng = random.Random(int(sys.argv[1]))
    out = [f"/* Generated by firmware/isa/gen_isa_random.py {sys.argv[1]}: do not edit. */",
           "    .section .isa_random, \"ax\"", "    .option norvc", ""]
    for k in range(BODIES):
        out += body(rng, k)
    with open(sys.argv[2], "w") as fh:
        fh.write("\n".join(out))


if __name__ == "__main__":
    main()
