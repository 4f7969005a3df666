"""make bench: C++ figures from sidiff_bench, plus the Python ``process`` and
the NumPy reference, in one run; printed and written to BUILD/bench.json.

A benchmark, not a test: nothing here fails on a slow machine.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import sidiff


def _median_ns(fn, n: int, reps: int) -> float:
    times = []
    for _ in range(reps):
        t0 = time.perf_counter_ns()
        fn()
        times.append((time.perf_counter_ns() - t0) / n)
    return statistics.median(times)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--build", default="build")
    ap.add_argument("--samples", type=float, default=1e7, help="C++ samples per repetition")
    ap.add_argument("--reps", type=int, default=5)
    args = ap.parse_args()
    build = Path(args.build)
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
    n_py = 1_000_000
    t = np.arange(n_py) * cfg.h
    rng = np.random.default_rng(12345)
    y = 0.04 * np.sin(0.15 * t) + 0.01 * np.sin(3.0 * t) + rng.normal(0.0, 1e-4, n_py)
    c = sidiff.Cascade(cfg)

    def run_py():
        c.reset()
        c.process(y)

    res["python_process_ns"] = _median_ns(run_py, n_py, args.reps)
    res["python_process_samples"] = n_py
    res["python_over_cpp_loop"] = res["python_process_ns"] / res["cpp_columns_loop_ns"]

    n_ref = 10_000
    ref = sidiff.ReferenceCascade(cfg)

    def run_ref():
        ref.reset()
        ref.process(y[:n_ref])

    res["reference_ns"] = _median_ns(run_ref, n_ref, 3)
    res["reference_samples"] = n_ref
    res["reference_over_cpp"] = res["reference_ns"] / res["cascade_adaptive_double_ns"]

    res["build_flags"] = "-O2 (x86-64 baseline: " + res["simd"] + ")"
    if native is not None:
        native["build_flags"] = "-O2 -march=native (" + native["simd"] + ")"
        res["native"] = native
    (build / "bench.json").write_text(json.dumps(res, indent=2) + "\n")
    rows = [
        ("Cascade<double> adaptive", res["cascade_adaptive_double_ns"], res["floor_double_ns"]),
        ("Cascade<float> adaptive", res["cascade_adaptive_float_ns"], res["floor_float_ns"]),
        ("Cascade<double> constant", res["cascade_constant_double_ns"], res["floor_constant_double_ns"]),
        ("Cascade<float> constant", res["cascade_constant_float_ns"], res["floor_constant_float_ns"]),
    ]
    print(f"sidiff benchmark: medians of {args.reps} runs; C++ over {int(args.samples)} samples at h = {res['h_s']} s")
    print()
    print("| what | ns/sample | floor ns/sample | ratio to floor |")
    print("|---|---|---|---|")
    for name, ns, fl in rows:
        print(f"| {name} | {ns:.2f} | {fl:.2f} | {ns / fl:.2f} |")
    print()
    print()
    print("| build | adaptive double / floor (target ≤ 1.3) | Bank<float,16> speed-up (≥ 6) | Bank<double,8> speed-up (≥ 3) |")
    print("|---|---|---|---|")
    for r in [res] + ([native] if native else []):
        print(f"| {r['build_flags']} | {r['floor_bound_ratio']:.2f} ({r['cascade_adaptive_double_ns']:.1f} / "
              f"{r['floor_double_ns']:.1f} ns) | {r['bank_float16_speedup']:.2f} "
              f"({r['bank_float16_per_channel_ns']:.2f} ns/channel) | {r['bank_double8_speedup']:.2f} "
              f"({r['bank_double8_per_channel_ns']:.2f} ns/channel) |")
    print()
    print(f"C++ loop storing the 12 columns (as the bindings do): {res['cpp_columns_loop_ns']:.2f} ns/sample")
    print(f"Python Cascade.process, 10^6 samples: {res['python_process_ns']:.2f} ns/sample "
          f"({res['python_over_cpp_loop']:.2f}x the C++ loop)")
    print(f"NumPy reference, 10^4 samples: {res['reference_ns'] / 1000:.1f} us/sample "
          f"({res['reference_over_cpp']:.0f}x the C++ cascade)")
    print(f"sizeof: Cascade<double> {res['sizeof_cascade_double']} B, Cascade<float> {res['sizeof_cascade_float']} B, "
          f"SosFilter<double> {res['sizeof_sos_filter_double']} B, Config {res['sizeof_config']} B, "
          f"CascadeState<double> {res['sizeof_state_double']} B")
    print(f"written to {build / 'bench.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
