/* SPDX-License-Identifier: MIT */
/* Memory of QEMU's mps2-an386 (Cortex-M4F): code in SSRAM1 at 0 (the "flash"
 * of this board: read-only here by convention), data in SSRAM2/3. The stack
 * is the top 16 KiB of RAM; startup.cpp paints it to measure its high-water
 * mark. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
_stack_size = 16K;
ENTRY(Reset_Handler)

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
  .text : {
    *(.text*)
    KEEP(*(.init)) KEEP(*(.fini))
  } > FLASH
  .rodata : { *(.rodata*) } > FLASH
  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : { __exidx_start = .; *(.ARM.exidx*) __exidx_end = .; } > FLASH
  .init_array : {
    __preinit_array_start = .; KEEP(*(.preinit_array)) __preinit_array_end = .;
    __init_array_start = .; KEEP(*(SORT(.init_array.*))) KEEP(*(.init_array)) __init_array_end = .;
    __fini_array_start = .; KEEP(*(.fini_array)) __fini_array_end = .;
  } > FLASH
  _sidata = LOADADDR(.data);
  .data : ALIGN(8) { _sdata = .; *(.data*) . = ALIGN(8); _edata = .; } > RAM AT > FLASH
  .bss (NOLOAD) : ALIGN(8) { _sbss = .; __bss_start__ = .; *(.bss*) *(COMMON) . = ALIGN(8); _ebss = .; __bss_end__ = .; } > RAM
  .heap (NOLOAD) : ALIGN(8) { end = .; _end = .; __end__ = .; . = . + 64K; __heap_limit = .; } > RAM
  .stack (NOLOAD) : ALIGN(8) { _stack_bottom = .; . = . + _stack_size; _stack_top = .; } > RAM
}
