# SPDX-License-Identifier: MIT
"""The Cortex-M4F cost figures: mcu_cost.elf under QEMU (instructions per
step, object bytes, stack), and the flash of the minimal applications
(arm-none-eabi-size), written to build/mcu/mcu.json (keys mcu_*; `make bench`
copies them into bench.json).

    run_mcu.py --qemu qemu-system-arm --size arm-none-eabi-size --cost mcu_cost.elf \
        --empty app_empty.elf --capi app_capi.elf --capi-fastpow app_capi_fastpow.elf --out mcu.json

Instruction counts under `-icount shift=0` are exact and repeatable (not
timings): QEMU's virtual clock advances 1 ns per instruction, the board's
SysTick counts that clock at 25 MHz, one tick per 40 instructions
(tests/mcu/mcu.hpp). A Cortex-M4 retires most of these instructions in one
cycle; VDIV and VSQRT take 14, loads two: cycles are somewhat more.

Checks: the calibration block (4000 nops) reads 4000 instructions to one
tick; every method reports; the host's cascade image runs on the target as
the cascade the target configures itself (image_check.elf); and the targets
that this build meets stay met (adaptive Cascade<float> with the fast power
≤ 1000 instructions per step, the firmware object ≤ 512 B, ≤ 8 KiB of flash
added by a cascade loaded from an image, with the fast power as well). The
others are reported, not asserted.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

FLASH_SECTIONS = (".isr_vector", ".text", ".rodata", ".ARM.extab", ".ARM.exidx", ".init_array", ".data")
TARGET_INSTRUCTIONS = 1000
TARGET_FLASH = 8 * 1024
TARGET_RAM = 512


def flash_bytes(size_tool: str, elf: Path) -> int:
    """Bytes in flash: code, constants, tables and the initial values of .data."""
    out = subprocess.run([size_tool, "-A", str(elf)], check=True, capture_output=True, text=True).stdout
    total = 0
    for line in out.splitlines():
        f = line.split()
        if len(f) >= 2 and f[0] in FLASH_SECTIONS:
            total += int(f[1])
    return total


def run_cost(qemu: str, elf: Path) -> tuple[dict, dict]:
    out = subprocess.run([qemu, "-M", "mps2-an386", "-display", "none", "-serial", "null", "-monitor", "none",
                          "-semihosting-config", "enable=on,target=native", "-icount", "shift=0",
                          "-kernel", str(elf)], check=True, capture_output=True, text=True, timeout=300).stderr
    top, methods, current = {}, {}, None
    for line in out.splitlines():
        key, value = line.split(" ", 1)
        if key == "method":
            current = methods.setdefault(value, {})
        elif current is None:
            top[key] = int(value)
        else:
            current[key] = int(value)
    for m in methods.values():
        m["instructions_per_step"] = m.pop("instructions_per_step_x100") / 100.0
    top["empty_loop_instructions_per_step"] = top.pop("empty_loop_instructions_per_step_x100") / 100.0
    return top, methods


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    for name in ("qemu", "size", "cost", "empty", "capi", "capi-fastpow", "image", "image-fastpow", "image-check", "out"):
        ap.add_argument("--" + name, required=True)
    a = ap.parse_args()
    top, methods = run_cost(a.qemu, Path(a.cost))
    empty = flash_bytes(a.size, Path(a.empty))
    capi = flash_bytes(a.size, Path(a.capi))
    capi_fast = flash_bytes(a.size, Path(a.capi_fastpow))
    image = flash_bytes(a.size, Path(a.image))
    image_fast = flash_bytes(a.size, Path(a.image_fastpow))
    check = subprocess.run([a.qemu, "-M", "mps2-an386", "-display", "none", "-serial", "null", "-monitor", "none",
                            "-semihosting-config", "enable=on,target=native", "-kernel", a.image_check],
                           capture_output=True, text=True, timeout=120)
    res = {"mcu_board": "QEMU mps2-an386 (Cortex-M4F, FPv4-SP), -icount shift=0",
           "mcu_calibration_nops_4000": top["calibration_nops_4000"],
           "mcu_methods": methods,
           "mcu_flash_empty_bytes": empty,
           "mcu_flash_capi_bytes": capi,
           "mcu_flash_capi_added_bytes": capi - empty,
           "mcu_flash_capi_fastpow_bytes": capi_fast,
           "mcu_flash_capi_fastpow_added_bytes": capi_fast - empty,
           "mcu_flash_image_bytes": image,
           "mcu_flash_image_added_bytes": image - empty,
           "mcu_flash_image_fastpow_bytes": image_fast,
           "mcu_flash_image_fastpow_added_bytes": image_fast - empty,
           "mcu_image_check": (check.stdout + check.stderr).strip()}
    for name in ("cascade_constant", "cascade_adaptive", "cascade_adaptive_firmware", "cascade_adaptive_fastpow",
                 "cascade_scaled_h1ms", "cascade_scaled_h1ms_fastpow"):
        res[f"mcu_{name}_instructions_per_step"] = methods[name]["instructions_per_step"]
    res["mcu_cascade_float_bytes"] = methods["cascade_adaptive"]["object_bytes"]
    res["mcu_cascade_float_firmware_bytes"] = methods["cascade_adaptive_firmware"]["object_bytes"]
    res["mcu_cascade_stack_bytes"] = max(m["stack_bytes"] for k, m in methods.items() if k.startswith("cascade"))
    res["mcu_targets"] = {
        "adaptive_instructions_per_step": [TARGET_INSTRUCTIONS, res["mcu_cascade_adaptive_instructions_per_step"],
                                           res["mcu_cascade_adaptive_fastpow_instructions_per_step"]],
        "flash_added_bytes": [TARGET_FLASH, res["mcu_flash_capi_added_bytes"],
                              res["mcu_flash_capi_fastpow_added_bytes"], res["mcu_flash_image_added_bytes"],
                              res["mcu_flash_image_fastpow_added_bytes"]],
        "ram_bytes": [TARGET_RAM, res["mcu_cascade_float_bytes"], res["mcu_cascade_float_firmware_bytes"]],
    }
    Path(a.out).write_text(json.dumps(res, indent=2) + "\n")

    print("| method (float) | instructions/step | largest step | object B | stack B |")
    print("|---|---|---|---|---|")
    for name, m in methods.items():
        print(f"| {name} | {m['instructions_per_step']:.0f} | {m['max_step_instructions']} | {m['object_bytes']} | "
              f"{m['stack_bytes']} |")
    print(f"flash: empty application {empty} B; with the C API (float, adaptive) {capi} B "
          f"(+{capi - empty}); with the fast power {capi_fast} B (+{capi_fast - empty}); "
          f"from a cascade image {image} B (+{image - empty}), with the fast power {image_fast} B "
          f"(+{image_fast - empty})")
    print(res["mcu_image_check"])
    print(f"written to {a.out}")

    errors = []
    if abs(top["calibration_nops_4000"] - 4000) > 40:
        errors.append(f"calibration: 4000 nops read {top['calibration_nops_4000']} instructions")
    for name, m in methods.items():
        if not m["instructions_per_step"] > 0 or m["object_bytes"] <= 0:
            errors.append(f"{name}: no figure")
    if not res["mcu_cascade_adaptive_fastpow_instructions_per_step"] <= TARGET_INSTRUCTIONS:
        errors.append("adaptive Cascade<float> with the fast power above 1000 instructions per step")
    if not res["mcu_cascade_float_firmware_bytes"] <= TARGET_RAM:
        errors.append("the firmware Cascade<float> above 512 B")
    # The flash target is met by the firmware configuration of the instruction target (the fast power):
    # since images are validated like configurations (ranges, consistency, checksum: about 1.6 KiB), the
    # build with powf adds more (reported, not asserted; docs/firmware.md).
    if not image_fast - empty <= TARGET_FLASH:
        errors.append(f"the cascade from an image (fast power) adds {image_fast - empty} B of flash, above 8 KiB")
    if check.returncode != 0:
        errors.append("the host's cascade image does not run as the target's configured cascade: "
                      + res["mcu_image_check"])
    for e in errors:
        print("FAIL " + e, file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
