# SPDX-License-Identifier: MIT
"""make bench: C++ figures from sidiff_bench (and sidiff_bench_native), plus the
Python ``process`` against the C++ loop and the NumPy reference against the C++
cascade; printed and written to BUILD/bench.json.

A benchmark, not a test: nothing here fails on a slow machine. Made to decide
on a shared one (bench/bench.cpp says how for the C++ figures):

- the process is pinned to one CPU (``os.sched_setaffinity``; the programs it
  starts inherit it): ``--cpu``, else the least busy allowed CPU over 0.3 s of
  /proc/stat; reported as ``pinned_cpu``;
- every figure is timed on the thread's CPU clock (``time.thread_time_ns``,
  CLOCK_THREAD_CPUTIME_ID, as the C++ side), so time spent descheduled is not
  counted, over repetitions; a figure is the minimum, with the median and the
  spread (p90 − min)/min, and a ratio is a quotient of minima;
- Python ``Cascade.process`` and the C++ loop it is compared with run in this
  one process, alternately (A/B, B/A, ...): the C++ loop through
  ``sidiff._core._bench_loop``, which times, in C++, the loop the bindings run
  (the twelve arrays allocated by NumPy's allocator, as the binding does, and
  the dispatched kernel writing them) on the same samples; so both sides
  share the CPU, the memory state, the allocator (NumPy advises huge pages for
  large arrays: with malloc's small pages the C++ loop's page faults alone
  cost it ~10 % more) and the kernel variant, and the ratio is the cost of
  Python around the loop (the call, the input check, the copy of y into the
  trace, the Trace object). The NumPy reference alternates in the same way
  with the C++ cascade alone (``_bench_loop(columns=False)``).
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import sidiff
from sidiff import _core
from sidiff.cascade import to_core_config


def _busy_jiffies() -> dict:
    out = {}
    with open("/proc/stat") as f:
        for line in f:
            parts = line.split()
            if parts[0].startswith("cpu") and parts[0] != "cpu":
                v = [int(x) for x in parts[1:]]
                out[int(parts[0][3:])] = (sum(v) - v[3] - (v[4] if len(v) > 4 else 0), sum(v))
    return out


def pin(cpu: int | None) -> int:
    """Pin this process to `cpu`, or to the least busy allowed CPU; returns it (-1: not pinned)."""
    if not hasattr(os, "sched_setaffinity"):
        return -1
    allowed = sorted(os.sched_getaffinity(0))
    if cpu is None:
        try:
            a = _busy_jiffies()
            time.sleep(0.3)
            b = _busy_jiffies()
            load = {c: (b[c][0] - a[c][0]) / max(1, b[c][1] - a[c][1]) for c in allowed if c in a and c in b}
            cpu = min(load, key=lambda c: (load[c], -c)) if load else allowed[-1]
        except OSError:
            cpu = allowed[-1]
    try:
        os.sched_setaffinity(0, {cpu})
    except OSError:
        return -1
    return cpu


def _stats(ns: list) -> dict:
    v = sorted(ns)
    at = lambda q: v[int(q * (len(v) - 1) + 0.5)]  # noqa: E731
    return {"min": v[0], "median": at(0.5), "p90": at(0.9), "spread": (at(0.9) - v[0]) / v[0]}


def _alternate(a, b, reps: int) -> tuple:
    """Per-sample times of `a` and `b` (each returns ns/sample), run A/B then B/A alternately."""
    ta, tb = [], []
    a()
    b()  # warm-up, not counted
    for r in range(reps):
        if r % 2 == 0:
            ta.append(a())
            tb.append(b())
        else:
            tb.append(b())
            ta.append(a())
    return _stats(ta), _stats(tb)


def machine() -> str:
    """The CPU model (Linux's /proc/cpuinfo) and the machine's number of CPUs (the benchmark pins itself to
    one), and the OS."""
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8", errors="replace").splitlines():
            key, _, value = line.partition(":")
            if key.strip() in ("model name", "Model", "Hardware") and value.strip():
                model = value.strip()
                break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} CPUs ({platform.system()} {platform.release()}, {platform.machine()})"


def main() -> int:
    started = time.perf_counter()
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--samples", type=float, default=3e5, help="C++ samples per repetition")
    ap.add_argument("--reps", type=int, default=21)
    ap.add_argument("--cpu", type=int, default=None, help="the CPU to pin to (default: the least busy)")
    args = ap.parse_args()
    build = Path(args.build)
    cpu = pin(args.cpu)
    cpp_json = build / "bench_cpp.json"
    subprocess.run([str(build / "sidiff_bench"), str(cpp_json), str(int(args.samples)), str(args.reps)],
                   check=True, stdout=subprocess.DEVNULL)
    res = json.loads(cpp_json.read_text())
    native = None
    if (build / "sidiff_bench_native").exists():
        native_json = build / "bench_cpp_native.json"
        subprocess.run([str(build / "sidiff_bench_native"), str(native_json), str(int(args.samples)),
                        str(args.reps)], check=True, stdout=subprocess.DEVNULL)
        native = json.loads(native_json.read_text())

    cfg = sidiff.preset("paper-adaptive")
    cfg.h = res["h_s"]
    core_cfg = to_core_config(cfg)
    n_py = 1_000_000
    t = np.arange(n_py) * cfg.h
    rng = np.random.default_rng(12345)
    y = 0.04 * np.sin(0.15 * t) + 0.01 * np.sin(3.0 * t) + rng.normal(0.0, 1e-4, n_py)
    c = sidiff.Cascade(cfg)

    def run_py() -> float:
        c.reset()
        t0 = time.thread_time_ns()
        trace = c.process(y)
        t1 = time.thread_time_ns()
        del trace  # freed after the clock stops, as the C++ loop's arrays
        return (t1 - t0) / n_py

    def run_cpp_columns() -> float:
        return float(_core._bench_loop(core_cfg, y, True))

    gc_was = gc.isenabled()
    gc.disable()
    try:
        py, loop = _alternate(run_py, run_cpp_columns, args.reps)
        n_ref = 5_000
        ref = sidiff.ReferenceCascade(cfg)
        y_ref = y[:n_ref]

        def run_ref() -> float:
            ref.reset()
            t0 = time.thread_time_ns()
            ref.process(y_ref)
            return (time.thread_time_ns() - t0) / n_ref

        def run_cpp_cascade() -> float:
            return float(_core._bench_loop(core_cfg, y_ref, False))

        reference, cascade = _alternate(run_ref, run_cpp_cascade, 5)
    finally:
        if gc_was:
            gc.enable()

    res["pinned_cpu"] = cpu  # this process's, which sidiff_bench inherited (its own report agrees)
    res["cpp_columns_loop_standalone_ns"] = res["cpp_columns_loop_ns"]  # sidiff_bench's, 3e5 samples
    res["python_process_ns"] = py["min"]
    res["python_process_median_ns"] = py["median"]
    res["python_process_spread"] = py["spread"]
    res["python_process_samples"] = n_py
    res["cpp_columns_loop_ns"] = loop["min"]  # in this process, alternating with python_process
    res["cpp_columns_loop_median_ns"] = loop["median"]
    res["cpp_columns_loop_spread"] = loop["spread"]
    res["cpp_columns_loop_samples"] = n_py
    res["python_over_cpp_loop"] = py["min"] / loop["min"]
    res["reference_ns"] = reference["min"]
    res["reference_spread"] = reference["spread"]
    res["reference_samples"] = n_ref
    res["cpp_cascade_in_process_ns"] = cascade["min"]
    res["cpp_cascade_in_process_spread"] = cascade["spread"]
    res["reference_over_cpp"] = reference["min"] / cascade["min"]

    res["build_flags"] = f"default build, dispatched: {res['dispatch_variant']} ({res['simd']})"
    if native is not None:
        native["build_flags"] = "-O2 -march=native, inline (" + native["simd"] + ")"
        res["native"] = native
    # The Cortex-M4F figures of `make mcu` (instruction counts under QEMU, flash, RAM: not timings),
    # when that target has run: its mcu_* keys beside this machine's.
    mcu = build / "mcu" / "mcu.json"
    if mcu.exists():
        res.update(json.loads(mcu.read_text()))
    res["command"] = "make bench"
    res["machine"] = machine()
    res["run_time_s"] = round(time.perf_counter() - started, 1)
    (build / "bench.json").write_text(json.dumps(res, indent=2) + "\n")

    def fig(r, key):
        return f"{r[key + '_ns']:.2f} (±{100 * r[key + '_spread']:.0f} %)"

    print(f"sidiff benchmark: minima of {args.reps} interleaved repetitions on the thread's CPU clock, pinned to "
          f"CPU {cpu}; C++ over {int(args.samples)} samples at h = {res['h_s']} s; kernels: {res['dispatch_variant']} "
          f"(available: {res.get('dispatch_available', '?')})")
    print(f"Command: make bench. Machine: {res['machine']}. Run time: {res['run_time_s']:.0f} s (the C++ programs "
          "and the Python rounds; the build and make mcu before them not counted).")
    print("(± = spread, (p90 − min)/min over the repetitions)")
    print()
    print("| build | what | ns/sample | floor ns/sample | ratio to floor |")
    print("|---|---|---|---|---|")
    for r in [res] + ([native] if native else []):
        for name, key, fl, ratio in [
            ("Cascade<double> adaptive", "cascade_adaptive_double", "floor_double", "floor_ratio_adaptive_double"),
            ("Cascade<float> adaptive", "cascade_adaptive_float", "floor_float", "floor_ratio_adaptive_float"),
            ("Cascade<double> constant", "cascade_constant_double", "floor_constant_double",
             "floor_ratio_constant_double"),
            ("Cascade<float> constant", "cascade_constant_float", "floor_constant_float", "floor_ratio_constant_float"),
        ]:
            print(f"| {r['dispatch_variant']} | {name} | {fig(r, key)} | {fig(r, fl)} | {r[ratio]:.2f} |")
    print()
    print("| build | adaptive double / floor (target ≤ 1.3) | Bank<float,16> speed-up (≥ 6) | "
          "Bank<double,8> speed-up (≥ 3) |")
    print("|---|---|---|---|")
    for r in [res] + ([native] if native else []):
        print(f"| {r['build_flags']} | {r['floor_bound_ratio']:.2f} | {r['bank_float16_speedup']:.2f} "
              f"({fig(r, 'bank_float16_per_channel')} ns/channel) | {r['bank_double8_speedup']:.2f} "
              f"({fig(r, 'bank_double8_per_channel')} ns/channel) |")
    print()
    print(f"Python Cascade.process, 10^6 samples: {py['min']:.2f} ns/sample (±{100 * py['spread']:.0f} %), "
          f"the C++ loop storing the same columns, alternately in the same process: {loop['min']:.2f} "
          f"(±{100 * loop['spread']:.0f} %): {res['python_over_cpp_loop']:.2f}x (target ≤ 1.1)")
    print(f"NumPy reference, {n_ref} samples: {reference['min'] / 1000:.1f} us/sample "
          f"({res['reference_over_cpp']:.0f}x the C++ cascade, {cascade['min']:.1f} ns/sample)")
    print(f"sizeof: Cascade<double> {res['sizeof_cascade_double']} B, Cascade<float> {res['sizeof_cascade_float']} B, "
          f"SosFilter<double> {res['sizeof_sos_filter_double']} B, Config {res['sizeof_config']} B, "
          f"CascadeState<double> {res['sizeof_state_double']} B, Bank<float,16> {res['sizeof_bank_float16']} B, "
          f"Bank<double,8> {res['sizeof_bank_double8']} B")
    print(f"kalman_bank (49 lanes), ns/sample, {res['dispatch_variant']} build: double "
          f"{res['kalman_bank_double_ns']:.1f} = {res['kalman_bank_ratio_adaptive_double']:.2f}x the adaptive "
          f"Cascade<double> (target ≤ 8), float {res['kalman_bank_float_ns']:.1f}")
    if "mcu_methods" in res and "kalman_bank" in res["mcu_methods"]:
        kb = res["mcu_methods"]["kalman_bank"]
        print(f"Cortex-M4F kalman_bank<float>: {kb['instructions_per_step']:.0f} instructions/step "
              f"(worst step {kb['max_step_instructions']}; target ≤ 6000), object {kb['object_bytes']} B "
              f"(target ≤ 2048), stack {kb['stack_bytes']} B")
    if "mcu_cascade_adaptive_instructions_per_step" in res:
        print(f"Cortex-M4F ({res['mcu_board']}): adaptive Cascade<float> "
              f"{res['mcu_cascade_adaptive_instructions_per_step']:.0f} instructions/step, "
              f"{res['mcu_cascade_adaptive_fastpow_instructions_per_step']:.0f} with the fast power; "
              f"firmware object {res['mcu_cascade_float_firmware_bytes']} B; flash added "
              f"{res['mcu_flash_capi_added_bytes']} B configured on the target, "
              f"{res['mcu_flash_image_added_bytes']} B from a cascade image (build/mcu/mcu.json)")
    else:
        print("Cortex-M4F figures: run `make mcu` (or `make test`) first")
    print(f"written to {build / 'bench.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
