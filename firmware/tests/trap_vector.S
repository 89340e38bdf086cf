/* Test trap handler: records mcause, mtval, mepc and mstatus, counts the trap and resumes
   after the trapping instruction. Interrupts go to irq_handler (which must not return). */
    .text
    .globl trap_vector
    .align 4
trap_vector:
    csrw    mscratch, t0
    la      t0, trap_save
    sw      t1, 0(t0)
    sw      t2, 4(t0)
    csrr    t1, mcause
    bltz    t1, 1f
    la      t2, trap_cause
    sw      t1, 0(t2)
    csrr    t1, mtval
    la      t2, trap_tval
    sw      t1, 0(t2)
    csrr    t1, mepc
    la      t2, trap_epc
    sw      t1, 0(t2)
    addi    t1, t1, 4
    csrw    mepc, t1
    csrr    t1, mstatus
    la      t2, trap_status
    sw      t1, 0(t2)
    la      t2, trap_count
    lw      t1, 0(t2)
    addi    t1, t1, 1
    sw      t1, 0(t2)
    lw      t1, 0(t0)
    lw      t2, 4(t0)
    csrr    t0, mscratch
    mret
1:  j       irq_handler

    .weak   irq_handler
irq_handler:
    li      a0, 99
    call    exit

    .bss
    .align 2
    .globl trap_cause, trap_tval, trap_epc, trap_status, trap_count
trap_save:   .space 8
trap_cause:  .space 4
trap_tval:   .space 4
trap_epc:    .space 4
trap_status: .space 4
trap_count:  .space 4
