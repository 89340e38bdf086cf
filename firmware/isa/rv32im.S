/* RV32I and M edge cases. Self-checking: exits 0, or the number of the first failing check. */
#define TEST(n, expect) li s11, n; li t6, expect; bne a0, t6, fail
#define RR(n, insn, expect, a, b) li a1, a; li a2, b; insn a0, a1, a2; TEST(n, expect)
#define RI(n, insn, expect, a, imm) li a1, a; insn a0, a1, imm; TEST(n, expect)

    .text
    .globl main
main:
    /* Division by zero and overflow (M spec table). */
    RR(1, div, -1, 7, 0)
    RR(2, divu, 0xffffffff, 7, 0)
    RR(3, rem, 7, 7, 0)
    RR(4, remu, 7, 7, 0)
    RR(5, div, 0x80000000, 0x80000000, -1)
    RR(6, rem, 0, 0x80000000, -1)
    RR(7, div, -3, 7, -2)
    RR(8, rem, 1, 7, -2)
    RR(9, div, -3, -7, 2)
    RR(10, rem, -1, -7, 2)
    RR(11, divu, 0x7fffffff, 0xfffffffe, 2)
    RR(12, remu, 1, 0xffffffff, 2)
    /* Multiplication high parts. */
    RR(13, mul, 0, 0x80000000, 0x80000000)
    RR(14, mulh, 0x40000000, 0x80000000, 0x80000000)
    RR(15, mulhu, 0xfffffffe, 0xffffffff, 0xffffffff)
    RR(16, mulhsu, 0xffffffff, -1, 0xffffffff)
    RR(17, mulh, 0xffffffff, -1, 1)
    RR(18, mulhu, 0, -1, 1)
    RR(19, mul, 2, 0x7fffffff, 0xfffffffe)
    /* Shifts use the low five bits of rs2. */
    RR(20, sll, 2, 1, 33)
    RR(21, srl, 1, 0x80000000, 31)
    RR(22, sra, 0xffffffff, 0x80000000, 31)
    RR(23, sra, 0xc0000000, 0x80000000, 0x21)
    RI(24, srai, 0xfff00000, 0x80000000, 11)
    RI(25, srli, 0x00100000, 0x80000000, 11)
    RI(26, slli, 0x80000000, 1, 31)
    /* Comparisons, signed and unsigned; immediates are sign-extended. */
    RR(27, slt, 1, -1, 1)
    RR(28, sltu, 0, -1, 1)
    RI(29, sltiu, 1, 5, -1)
    RI(30, slti, 0, 5, -1)
    RI(31, sltiu, 0, -1, -1)
    RI(32, xori, 0xfffff800, 0, -2048)
    RI(33, andi, 0x0000fff0, 0x0000fff0, 0xff0 - 0x1000)
    RI(34, addi, 0x7ffff800, 0x80000000, -2048)
    /* Loads sign- or zero-extend. The scratch word is on the stack: private to the thread
       when the test runs on SIMT lanes (tests/simt/test_simt_isa.cpp). */
    addi sp, sp, -16
    mv   a3, sp
    li   a4, 0x80ff7f01
    sw   a4, 0(a3)
    lb   a0, 3(a3);  TEST(35, 0xffffff80)
    lbu  a0, 3(a3);  TEST(36, 0x80)
    lb   a0, 1(a3);  TEST(37, 0x7f)
    lh   a0, 2(a3);  TEST(38, 0xffff80ff)
    lhu  a0, 2(a3);  TEST(39, 0x80ff)
    lh   a0, 0(a3);  TEST(40, 0x7f01)
    sb   zero, 1(a3)
    lw   a0, 0(a3);  TEST(41, 0x80ff0001)
    sh   a4, 2(a3)
    lw   a0, 0(a3);  TEST(42, 0x7f010001)
    /* x0 is hard-wired to zero. */
    addi zero, zero, 5
    mv   a0, zero;   TEST(43, 0)
    lw   zero, 0(a3)
    mv   a0, zero;   TEST(44, 0)
    /* lui / auipc / jal / jalr. */
    lui  a0, 0xfffff; TEST(45, 0xfffff000)
1:  auipc a0, 0
    la   a1, 1b
    sub  a0, a0, a1; TEST(46, 0)
    la   a1, 2f
    addi a1, a1, 1          /* jalr clears bit 0 of the target */
    jalr ra, 0(a1)
    j    fail
2:  la   a1, 2b
    sub  a0, ra, a1
    addi a0, a0, 4;  TEST(47, 0)
    jal  a5, 3f
3:  la   a1, 3b
    sub  a0, a5, a1; TEST(48, 0)
    /* Branches: signed vs unsigned. */
    li   a1, -1
    li   a2, 1
    li   s11, 49
    blt  a2, a1, fail
    bltu a1, a2, fail
    bge  a1, a2, fail
    bgeu a2, a1, fail
    beq  a1, a2, fail
    bne  a1, a1, fail
    li   a0, 0
    call exit
fail:
    mv   a0, s11
    call exit

