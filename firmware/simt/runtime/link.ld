/* SIMT kernel image in global memory (0x80000000): kernel entries (SIMT_KERNEL, kept even
   if unreferenced), code, read-only data (jump tables), data and bss. There is no heap and no
   shared stack: every thread's stack is its private, lane-interleaved local memory
   (firmware/include/simt.h). */
OUTPUT_ARCH("riscv")
ENTRY(_simt_start)
MEMORY { RAM (rwx) : ORIGIN = 0x80000000, LENGTH = 16M }
SECTIONS
{
  .text : { KEEP(*(.text.init)) KEEP(*(.text.simt_entry)) *(.text .text.*) } > RAM
  .rodata : { *(.rodata .rodata.* .srodata .srodata.*) } > RAM
  .data : {
    *(.data .data.*)
    __global_pointer$ = . + 0x800;
    *(.sdata .sdata.*)
  } > RAM
  . = ALIGN(16);
  .bss : { *(.sbss .sbss.* .bss .bss.* COMMON) } > RAM
  _end = .;
}
