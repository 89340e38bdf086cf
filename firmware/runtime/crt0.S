/* Bare-metal start-up for RV32IMF at 0x80000000: gp, sp, FPU on, .bss zeroed, main(),
   exit with main's value. mtvec stays 0 so that an unexpected trap is reported by the
   simulator (docs/isa.md "Faults"); a program installs its own handler if it wants one. */
    .section .text.init, "ax"
    .globl _start
_start:
    .option push
    .option norelax
    la      gp, __global_pointer$
    .option pop
    la      sp, __stack_top
    li      t0, 0x2000          /* mstatus.FS = Initial: enable the FPU */
    csrs    mstatus, t0
    csrwi   fcsr, 0
    la      t0, __bss_start
    la      t1, __bss_end
1:  bgeu    t0, t1, 2f
    sw      zero, 0(t0)
    addi    t0, t0, 4
    j       1b
2:  li      a0, 0
    li      a1, 0
    call    main
    call    exit
3:  j       3b
