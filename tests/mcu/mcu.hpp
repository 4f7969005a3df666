// SPDX-License-Identifier: MIT
// The Cortex-M4F test programs' view of the machine (QEMU mps2-an386):
// semihosting exit, the SysTick counter read around blocks of steps, and the
// stack high-water mark left by the paint of startup.cpp.
//
// Instructions: QEMU runs with `-icount shift=0`, so its virtual clock
// advances exactly 1 ns per executed instruction; SysTick counts the 25 MHz
// processor clock of the board from that virtual clock, one tick per 40
// instructions. A block of N steps read between two SysTick samples gives
// instructions per step to ±40/N (calibrated by the nop block in mcu_cost.cpp).
#pragma once

#include <cstdint>

namespace mcu {

inline std::uint32_t semihost(std::uint32_t op, const void* arg) noexcept {
  register std::uint32_t r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

/// Leave QEMU with exit status `code` (SYS_EXIT_EXTENDED, ADP_Stopped_ApplicationExit).
[[noreturn]] inline void exit(int code) noexcept {
  const std::uint32_t block[2] = {0x20026u, static_cast<std::uint32_t>(code)};
  semihost(0x20u, block);
  for (;;) {
  }
}

/// Write a NUL-terminated string to the host's standard output (SYS_WRITE0).
inline void write(const char* s) noexcept { semihost(0x04u, s); }

// SysTick (ARMv7-M ARM B3.3): 24-bit down-counter on the processor clock.
inline volatile std::uint32_t& syst_csr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E010u); }
inline volatile std::uint32_t& syst_rvr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E014u); }
inline volatile std::uint32_t& syst_cvr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E018u); }

constexpr std::uint32_t kTickMask = 0xFFFFFFu;
constexpr double kInstructionsPerTick = 40.0;  // 1 ns per instruction (icount shift 0), 25 MHz clock

inline void systick_start() noexcept {
  syst_rvr() = kTickMask;
  syst_cvr() = 0;
  syst_csr() = 0x5u;  // enable, processor clock, no interrupt
}
inline std::uint32_t systick() noexcept { return syst_cvr(); }
/// Ticks elapsed from `t0` to `t1` (down-counter; blocks are kept below one wrap, 2^24 ticks).
inline std::uint32_t ticks(std::uint32_t t0, std::uint32_t t1) noexcept { return (t0 - t1) & kTickMask; }

}  // namespace mcu

extern "C" std::uint32_t _stack_bottom, _stack_top;  // mps2_an386.ld

namespace mcu {

/// Paint the free stack again (a fresh high-water mark): every word below this
/// leaf function's stack pointer, which nothing uses (no interrupt is enabled).
__attribute__((noinline)) inline void paint_stack() noexcept {
  std::uint32_t* sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* p = &_stack_bottom; p < sp; ++p) *p = 0xC0FFEE11u;
}
/// Bytes of stack ever used (from the top to the deepest overwritten word).
inline std::uint32_t stack_used() noexcept {
  const std::uint32_t* p = &_stack_bottom;
  while (p < &_stack_top && *p == 0xC0FFEE11u) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&_stack_top) -
                                    reinterpret_cast<std::uintptr_t>(p));
}

}  // namespace mcu

namespace mcu {

/// Write "key value\n" (an unsigned integer) to the host's standard output.
inline void report(const char* key, std::uint32_t value) noexcept {
  char buf[16];
  int i = 15;
  buf[i] = '\0';
  do {
    buf[--i] = static_cast<char>('0' + value % 10u);
    value /= 10u;
  } while (value != 0u && i > 0);
  write(key);
  write(" ");
  write(buf + i);
  write("\n");
}

}  // namespace mcu
