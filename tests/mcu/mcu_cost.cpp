// SPDX-License-Identifier: MIT
// The cost of a step on the Cortex-M4F (QEMU mps2-an386, -icount shift=0):
// instructions per step of Cascade<float> (constant, adaptive, the scaled preset) and of
// every baseline in float, the object's bytes and the stack a step uses.
// Prints "key value" lines that run_mcu.py turns into build/mcu/mcu.json.
//
// Method: N steps of a noisy two-sine signal between two SysTick reads
// (mcu.hpp: 40 instructions per tick), less the same loop around an empty
// body; the largest single step is read the same way, step by step. A
// calibration block of 4000 nops must read 4000 instructions.
#include <sidiff/baselines.hpp>
#include <sidiff/cascade.hpp>
#include <sidiff/sidiff.h>

#include <cmath>
#include <cstdint>

#include "mcu.hpp"

namespace {

constexpr int kN = 2000;
float g_y[kN];
volatile float g_sink;

void make_signal(double h) {
  std::uint32_t s = 12345u;
  for (int k = 0; k < kN; ++k) {
    float u = 0.0f;  // about N(0, 1): the sum of four uniforms, centred and scaled
    for (int j = 0; j < 4; ++j) {
      s = s * 1664525u + 1013904223u;
      u += static_cast<float>(s >> 8) * (1.0f / 16777216.0f);
    }
    const float noise = (u - 2.0f) * 1.7320508f;
    const float t = static_cast<float>(k * h);
    g_y[k] = 0.04f * std::sin(0.15f * t) + 0.01f * std::sin(3.0f * t) + 1e-4f * noise;
  }
}

__attribute__((noinline)) std::uint32_t nop_block() {
  const std::uint32_t t0 = mcu::systick();
  __asm__ volatile(".rept 4000\n nop\n .endr" ::: "memory");
  const std::uint32_t t1 = mcu::systick();
  return mcu::ticks(t0, t1);
}

__attribute__((noinline)) std::uint32_t empty_loop() {
  float acc = 0.0f;
  const std::uint32_t t0 = mcu::systick();
  for (int k = 0; k < kN; ++k) {
    acc += g_y[k];
    __asm__ volatile("" : "+t"(acc));
  }
  const std::uint32_t t1 = mcu::systick();
  g_sink = acc;
  return mcu::ticks(t0, t1);
}

// One step out of line, so that its stack frame lies below the caller's painted stack.
template <class D, class Out>
__attribute__((noinline)) float step_out_of_line(D& d, Out out, float y) {
  return out(d.step(y));
}

// Steps of `d` (warmed up on the signal first): total ticks of the block and the largest single step.
template <class D, class Out>
__attribute__((noinline)) void measure(const char* name, D& d, Out out, std::uint32_t floor,
                                       std::uint32_t bytes = sizeof(D)) {
  for (int k = 0; k < kN; ++k) g_sink = out(d.step(g_y[k]));  // past the start-up transient
  float acc = 0.0f;
  const std::uint32_t t0 = mcu::systick();
  for (int k = 0; k < kN; ++k) {
    acc += out(d.step(g_y[k]));
    __asm__ volatile("" : "+t"(acc));
  }
  const std::uint32_t t1 = mcu::systick();
  g_sink = acc;
  std::uint32_t worst = 0;
  for (int k = 0; k < kN; ++k) {
    const std::uint32_t a = mcu::systick();
    g_sink = out(d.step(g_y[k]));
    const std::uint32_t b = mcu::systick();
    const std::uint32_t t = mcu::ticks(a, b);
    worst = t > worst ? t : worst;
  }
  // Stack: the deepest word a step (its call included) writes below this frame.
  mcu::paint_stack();
  const std::uint32_t before = mcu::stack_used();
  for (int k = 0; k < kN; ++k) g_sink = step_out_of_line(d, out, g_y[k]);
  const std::uint32_t after = mcu::stack_used();

  const std::uint32_t total = mcu::ticks(t0, t1);
  const double per_step = (static_cast<double>(total) - static_cast<double>(floor)) * mcu::kInstructionsPerTick / kN;
  mcu::write("method ");
  mcu::write(name);
  mcu::write("\n");
  mcu::report("instructions_per_step_x100", static_cast<std::uint32_t>(per_step * 100.0 + 0.5));
  mcu::report("max_step_instructions", static_cast<std::uint32_t>(worst * mcu::kInstructionsPerTick));
  mcu::report("object_bytes", bytes);
  mcu::report("stack_bytes", after - before);
}

template <class Scalar>
float acceleration_out(const sidiff::Estimate<Scalar>& e) {
  return e.acceleration();  // every method's estimate (differentiator.hpp)
}

// The C API as the `firmware` preset builds it (-Os, float, high-pass up to order 4).
struct CApi {
  sidiff_cascade* c = nullptr;
  sidiff_estimate step(float y) noexcept { return sidiff_cascade_step(c, y); }
};
float capi_out(const sidiff_estimate& e) { return e.z2_b; }
alignas(16) unsigned char g_capi_memory[SIDIFF_CASCADE_MAX_SIZE];

template <class C>
void cascade(const char* name, const sidiff::Config& cfg, std::uint32_t floor) {
  static C c;  // static: measured objects are not on the stack
  if (!c.configure(cfg).ok()) mcu::exit(2);
  c.reset();
  measure(name, c, acceleration_out<float>, floor);
}

}  // namespace

int main() {
  mcu::systick_start();
  mcu::report("calibration_nops_4000", static_cast<std::uint32_t>(nop_block() * mcu::kInstructionsPerTick));
  const std::uint32_t floor = empty_loop();
  mcu::report("empty_loop_instructions_per_step_x100",
              static_cast<std::uint32_t>(floor * mcu::kInstructionsPerTick * 100.0 / kN));

  // The full object and the firmware one (high-pass up to order 4, no configuration copy), with
  // std::pow and with detail::fast_powf.
  using Full = sidiff::Cascade<float>;
  using Firmware = sidiff::Cascade<float, sidiff::FirmwareOptions<false>>;
  using FirmwareFast = sidiff::Cascade<float, sidiff::FirmwareOptions<true>>;
  make_signal(0.2);
  cascade<Full>("cascade_constant", sidiff::presets::paper_constant(), floor);
  cascade<Full>("cascade_adaptive", sidiff::presets::paper_adaptive(), floor);
  cascade<Firmware>("cascade_adaptive_firmware", sidiff::presets::paper_adaptive(), floor);
  cascade<FirmwareFast>("cascade_constant_fastpow", sidiff::presets::paper_constant(), floor);
  cascade<FirmwareFast>("cascade_adaptive_fastpow", sidiff::presets::paper_adaptive(), floor);
  {
    sidiff_config cfg;
    sidiff_config_paper_adaptive(&cfg);
    CApi capi;
    if (sidiff_cascade_init(g_capi_memory, sizeof g_capi_memory, &cfg, &capi.c) != SIDIFF_OK) mcu::exit(2);
    measure("capi_adaptive", capi, capi_out, floor, static_cast<std::uint32_t>(sidiff_cascade_size()));
  }
  make_signal(0.001);
  cascade<Full>("cascade_scaled_h1ms", sidiff::presets::scaled(0.001), floor);
  cascade<FirmwareFast>("cascade_scaled_h1ms_fastpow", sidiff::presets::scaled(0.001), floor);

  make_signal(0.2);
  // Outlier bursts of 1, 5 and 7 samples (kalman_bank's gate: a run dropped, one as long as its hold, one that
  // stays), so that the largest step is one of a run's.
  for (int k : {700, 1100, 1101, 1102, 1103, 1104, 1500, 1501, 1502, 1503, 1504, 1505, 1506}) g_y[k] += 0.3f;
  sidiff::baselines::for_each_method([&](auto tag) {
    using Tag = decltype(tag);
    using B = typename Tag::template type<float>;
    static B b;
    if (!b.configure(Tag::config_type::defaults(0.2)).ok()) mcu::exit(2);
    b.reset();
    measure(sidiff::baselines::to_string(Tag::method), b, acceleration_out<float>, floor);
  });
  return 0;
}
