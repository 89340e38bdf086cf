# Source of corpus/elf/tiny.elf (tiny_stripped.elf: the same, stripped), built with
#   riscv64-unknown-elf-gcc -march=rv32imf -mabi=ilp32f -nostdlib -nostartfiles -static \
#     -Wl,-N -Wl,-Ttext=0x80000000 -Wl,--build-id=none -o tiny.elf seed_tiny.S
.section .text
.globl _start
.type _start, @function
_start:
  la a0, counter
  lw a1, 0(a0)
  addi a1, a1, 1
  sw a1, 0(a0)
  j _start
.size _start, .-_start
.section .data
.globl tohost
.type tohost, @object
tohost: .word 0
.size tohost, 4
.section .bss
.globl counter
.type counter, @object
counter: .space 16
.size counter, 16
