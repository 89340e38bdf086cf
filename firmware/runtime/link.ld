/* Firmware image at the start of global memory (0x80000000): code, data, the HTIF tohost
   words, bss, heap (picolibc malloc) and a 64 KiB stack at the end of the first 16 MiB. */
OUTPUT_ARCH("riscv")
ENTRY(_start)
MEMORY { RAM (rwx) : ORIGIN = 0x80000000, LENGTH = 16M }
SECTIONS
{
  .text : { *(.text.init) *(.text .text.*) } > RAM
  .rodata : { *(.rodata .rodata.* .srodata .srodata.*) } > RAM
  . = ALIGN(64);
  .tohost : { KEEP(*(.tohost)) } > RAM
  .data : {
    *(.data .data.*)
    __global_pointer$ = . + 0x800;
    *(.sdata .sdata.*)
  } > RAM
  .tdata : { *(.tdata .tdata.*) } > RAM
  .tbss : { *(.tbss .tbss.*) } > RAM
  . = ALIGN(16);
  __bss_start = .;
  .bss : { *(.sbss .sbss.* .bss .bss.* COMMON) } > RAM
  . = ALIGN(16);
  __bss_end = .;
  __heap_start = .;
  __heap_end = ORIGIN(RAM) + LENGTH(RAM) - 0x10000;
  __stack_top = ORIGIN(RAM) + LENGTH(RAM);
  _end = __heap_start;
}
