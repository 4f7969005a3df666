# SPDX-License-Identifier: MIT
"""The Cortex-M4F golden check: golden_runner.elf (the float C API built for
the Cortex-M4F) on every cascade golden input of tests/data/golden, under
QEMU's mps2-an386 board, against the double NumPy reference's output.

    run_golden_mcu.py --qemu qemu-system-arm --elf golden_runner.elf \
        --golden tests/data/golden --work DIR --host-stream sidiff_stream [--report R.json]

Per golden file, the runner gets the configuration of the file's
sidiff_stream arguments (job.txt), the samples as float32 (in.bin), and
writes its estimates (out.bin); see golden_runner.cpp. Every output column
must follow the double reference within the float bounds of the tests
(BOUNDS below); `valid` exactly, non-finite values where the reference has
them. The same float computation on the host
(`sidiff_stream --float`) is compared too, and the report says whether the
two float runs are bit-identical (they need not be: newlib's powf/expf are
not glibc's).
"""

from __future__ import annotations

import argparse
import json
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np

COLUMNS = ("z1_a", "z2_a", "z1_b", "z2_b", "theta_a", "theta_b", "r_a", "r_b", "hp_a", "hp_b", "valid")

# Float against double, relative to the column's scale (max |reference|):
# the bounds of tests/python/test_scaled_law.py::test_float_follows_double
# (position 2e-5, velocity 4e-3, acceleration 3e-2: ⌈e⌋^α amplifies a float
# rounding δ near e = 0 to about δ^α, so the error depends on where e
# passes near 0). z1_b, stage b's estimate of the velocity, takes the
# velocity's bound. θ: the absolute bound of tests/python/test_cascade.py's
# float test (3e-4). r and hp, the noise filters' outputs in float: 1e-3 of
# their scale, the high-pass agreeing within 10 % at the edge of the float
# domain (tests/python/test_float_highpass.py) and far better at the golden
# files' f_c·h ≥ 1e-3. Those tests derive their bounds on their own
# scenarios; two golden files go further for float on any machine (α = 0.3
# in alpha_below_half, θ_b after the leading NaNs): there the bound is twice
# the error of the same float computation on the host (sidiff_stream
# --float), which shares the recursion's rounding and differs only in libm
# (newlib's powf and expf against glibc's). The measured worst figures, the
# target's and the host's, are in the report.
BOUNDS = {"z1_a": 2e-5, "z2_a": 4e-3, "z1_b": 4e-3, "z2_b": 3e-2, "r_a": 1e-3, "r_b": 1e-3, "hp_a": 1e-3,
          "hp_b": 1e-3}
THETA_BOUND = 3e-4


def job_lines(args: list[str]) -> list[str]:
    """The runner's job for sidiff_stream's arguments (--preset NAME, --set K=V ...)."""
    lines, i, sets = [], 0, []
    preset = None
    while i < len(args):
        if args[i] == "--preset":
            preset, i = args[i + 1], i + 2
        elif args[i] == "--set":
            sets.append(args[i + 1].split("=", 1))
            i += 2
        else:
            raise SystemExit(f"run_golden_mcu: unsupported argument {args[i]}")
    if preset == "scaled":  # made for its h: the first --set, as sidiff_stream wants it
        lines.append(f"preset scaled {sets.pop(0)[1]}")
    else:
        lines.append(f"preset {preset}")
    lines += [f"set {k} {v}" for k, v in sets]
    return lines


def parse_csv(text: str) -> tuple[list[str], np.ndarray]:
    """A spec §9 CSV (an empty field is NaN): its header and its values."""
    lines = text.splitlines()
    header = lines[0].split(",")
    rows = [[float(f) if f else float("nan") for f in ln.split(",")] for ln in lines[1:]]
    return header, np.array(rows, dtype=np.float64).reshape(len(rows), len(header))


def errors_of(out: np.ndarray, ref: np.ndarray) -> tuple[dict, list[str]]:
    """Per column: the error (θ absolute, the rest relative to the column's scale), and mismatches."""
    worst, errors = {}, []
    for j, col in enumerate(COLUMNS):
        a, g = out[:, j].astype(np.float64), ref[:, j]
        fin = np.isfinite(g)
        if not np.array_equal(np.isfinite(a), fin) or not np.array_equal(np.isnan(a), np.isnan(g)):
            errors.append(f"{col}: non-finite values where the reference has none (or the other way)")
            continue
        if not fin.any():
            continue
        d = np.abs(a[fin] - g[fin])
        if col == "valid":
            if d.max() != 0:
                errors.append("valid differs")
            continue
        if col.startswith("theta"):
            worst[col] = float(d.max())
        else:
            scale = float(np.max(np.abs(g[fin])))
            worst[col] = float(d.max() / scale) if scale > 0 else (0.0 if d.max() == 0 else float("inf"))
    return worst, errors


def read_stream(text: str) -> np.ndarray:
    """sidiff_stream's output: the runner's columns, in float."""
    cols, v = parse_csv(text)
    return v[:, [cols.index(c) for c in COLUMNS]].astype(np.float32)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--qemu", required=True)
    ap.add_argument("--elf", required=True, type=Path)
    ap.add_argument("--golden", required=True, type=Path)
    ap.add_argument("--work", required=True, type=Path)
    ap.add_argument("--host-stream", required=True, help="the host's sidiff_stream (its --float run)")
    ap.add_argument("--report", type=Path, default=None)
    ap.add_argument("--max-hp-order", type=int, default=8,
                    help="the C API's SIDIFF_C_MAX_HP_ORDER: a golden file beyond it must be refused, naming the field")
    args = ap.parse_args()

    cases = []
    for line in (args.golden / "manifest.txt").read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        name, rest = line.split(" ", 1)
        if "--method" not in rest:  # the baselines have no C API
            cases.append((name, shlex.split(rest)))
    report, errors = {"cases": {}}, []
    identical = 0
    for name, sargs in cases:
        work = args.work / name
        work.mkdir(parents=True, exist_ok=True)
        (work / "job.txt").write_text("\n".join(job_lines(sargs)) + "\n")
        _, inp = parse_csv((args.golden / f"{name}.in.csv").read_text())
        inp[:, 0].astype("<f4").tofile(work / "in.bin")
        (work / "out.bin").unlink(missing_ok=True)
        run = subprocess.run([args.qemu, "-M", "mps2-an386", "-display", "none", "-serial", "null", "-monitor",
                              "none", "-semihosting-config", "enable=on,target=native", "-icount", "shift=0",
                              "-kernel", str(args.elf.resolve())],
                             cwd=work, capture_output=True, text=True, timeout=120)
        over = [k for k, v in (a.split("=", 1) for a in sargs if a.startswith("stages.") and "hp_order=" in a)
                if int(v) > args.max_hp_order]
        if over:  # beyond this build's capacity: refused with the field's name (hp_order_capacity)
            if run.returncode != 2 or over[0] not in run.stderr:
                errors.append(f"{name}: hp_order above {args.max_hp_order} not refused with {over[0]} "
                              f"({run.returncode}: {run.stderr.strip()})")
            else:
                report["cases"][name] = {"refused": run.stderr.strip()}
            continue
        if run.returncode != 0:
            errors.append(f"{name}: the runner failed ({run.returncode}): {run.stdout.strip()} {run.stderr.strip()}")
            continue
        out = np.fromfile(work / "out.bin", dtype="<f4").reshape(-1, len(COLUMNS))
        header, ref = parse_csv((args.golden / f"{name}.out.csv").read_text())
        if out.shape[0] != ref.shape[0]:
            errors.append(f"{name}: {out.shape[0]} rows, the reference has {ref.shape[0]}")
            continue
        ref = ref[:, [header.index(c) for c in COLUMNS]]
        host = read_stream(subprocess.run([args.host_stream, "--float", *sargs],
                                          stdin=open(args.golden / f"{name}.in.csv"), capture_output=True,
                                          text=True, check=True).stdout)
        worst, errs = errors_of(out, ref)
        host_worst, _ = errors_of(host, ref)
        errors += [f"{name} {e}" for e in errs]
        for col, err in worst.items():
            bound = max(THETA_BOUND if col.startswith("theta") else BOUNDS[col], 2.0 * host_worst[col])
            if not err <= bound:
                errors.append(f"{name} {col}: {err:.3g} > {bound:.3g}")
        same = host.shape == out.shape and np.array_equal(host.view(np.uint32), out.view(np.uint32))
        rows_differ = int(np.sum(np.any(host.view(np.uint32) != out.view(np.uint32), axis=1)))
        case = {"rows": int(out.shape[0]), "worst": worst, "host_float_worst": host_worst,
                "bit_identical_to_host_float": bool(same), "rows_differing_from_host_float": rows_differ}
        identical += int(same)
        report["cases"][name] = case
    report["scenarios"] = len(cases)
    report["errors"] = errors
    report["bit_identical_to_host_float"] = identical
    if args.report:
        args.report.write_text(json.dumps(report, indent=2) + "\n")
    for name, case in report["cases"].items():
        if "refused" in case:
            print(f"mcu golden {name}: refused as expected ({case['refused']})")
            continue
        w = ", ".join(f"{k} {v:.2g}" for k, v in case["worst"].items())
        extra = ("; bit-identical to the host's float" if case["bit_identical_to_host_float"]
                 else f"; {case['rows_differing_from_host_float']} of the rows differ from the host's float")
        print(f"mcu golden {name}: {case['rows']} rows, worst {w}{extra}")
    for e in errors:
        print("FAIL " + e, file=sys.stderr)
    print(f"mcu golden: {len(cases) - len({e.split()[0] for e in errors})}/{len(cases)} scenarios within the float bounds")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
