// SPDX-License-Identifier: MIT
// Start-up of the Cortex-M4F test programs on QEMU's mps2-an386: the vector
// table, the reset handler (FPU on, .data copied, .bss zeroed, static
// constructors, main, exit through semihosting), and the stack paint that
// lets a program measure its stack's high-water mark (mcu.hpp).
#include <cstdint>

#include "mcu.hpp"

extern "C" {
extern std::uint32_t _sidata, _sdata, _edata, _sbss, _ebss;
extern void (*__preinit_array_start[])(), (*__preinit_array_end[])();
extern void (*__init_array_start[])(), (*__init_array_end[])();
int main();
void Reset_Handler();
void Default_Handler();
// newlib's __libc_init_array is not used: these programs link without the start files.
void _init() {}
void _fini() {}
}

void Default_Handler() {
  // A fault: leave QEMU with a failure status (semihosting SYS_EXIT, not "application exit").
  mcu::write("mcu: fault\n");
  mcu::exit(3);
}

__attribute__((section(".isr_vector"), used)) void (*const g_vectors[16])() = {
    reinterpret_cast<void (*)()>(&_stack_top),
    Reset_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    Default_Handler,
    Default_Handler,
    nullptr,
    Default_Handler,
    Default_Handler};

void Reset_Handler() {
  // CP10 and CP11 full access: the FPU (Cortex-M4 TRM, CPACR).
  *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u) |= (0xFu << 20);
  __asm__ volatile("dsb\n isb" ::: "memory");
  for (std::uint32_t *s = &_sidata, *d = &_sdata; d < &_edata;) *d++ = *s++;
  for (std::uint32_t* d = &_sbss; d < &_ebss;) *d++ = 0;
  // Paint the stack below the current frame (mcu.hpp reads the high-water mark).
  std::uint32_t* sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* p = &_stack_bottom; p < sp - 16; ++p) *p = 0xC0FFEE11u;
  for (auto f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (auto f = __init_array_start; f < __init_array_end; ++f) (*f)();
  mcu::exit(main());
}
