# SPDX-License-Identifier: MIT
"""The linked side of the one-definition proof of sidiff::simd (src/simd/kernels.inc).

    check_simd_isa.py --objdump OBJDUMP PROGRAM...

Disassembles each program and requires that every function using an AVX
instruction (a VEX or EVEX one: its mnemonic starts with ``v``) or an
AVX-512 mask instruction (``k...``) is one of the wide variants' kernels:
``sidiff::simd::avx2::...`` (no zmm or mask register) or
``sidiff::simd::avx512::...`` (told by their mangled names). Everything else in the program, the inline and
template code of Eigen and sidiff that other translation units share
included, must be baseline x86-64, so that the program runs on a CPU without
AVX (where the dispatcher picks the sse2 variant). Positive control: the
program must hold the kernels of the avx512 (or, without it, avx2) variant,
with wide instructions, else the check would see nothing.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys

FUNC = re.compile(r"^[0-9a-f]+ <(.+)>:$")
INSN = re.compile(r"^\s+[0-9a-f]+:\s+([a-z][a-z0-9.]*)\s*(.*)$")
# Mangled names of functions in sidiff::simd::avx2 / sidiff::simd::avx512 (anonymous namespaces,
# templates and the compiler's clones included); demangled only to report.
AVX2 = "_ZN6sidiff4simd4avx2"
AVX512 = "_ZN6sidiff4simd6avx512"


def functions(objdump: str, path: str):
    """(name, [(mnemonic, operands)]) for every function of the program's text."""
    out = subprocess.run([objdump, "-d", "-w", "--no-show-raw-insn", path], capture_output=True, text=True,
                         check=True).stdout
    name, insns = None, []
    for line in out.splitlines():
        m = FUNC.match(line)
        if m:
            if name is not None:
                yield name, insns
            name, insns = m.group(1), []
            continue
        m = INSN.match(line)
        if m and name is not None:
            insns.append((m.group(1), m.group(2)))
    if name is not None:
        yield name, insns


def demangle(name: str) -> str:
    try:
        return subprocess.run(["c++filt", name], capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return name


def check(objdump: str, path: str) -> list:
    problems, kernels = [], {"avx2": 0, "avx512": 0}
    for name, insns in functions(objdump, path):
        wide = [(mn, ops) for mn, ops in insns if mn.startswith(("v", "k"))]
        if not wide:
            continue
        avx512 = [(mn, ops) for mn, ops in wide if mn.startswith("k") or "%zmm" in ops or re.search(r"%k[0-7]", ops)]
        if name.startswith(AVX512):
            kernels["avx512"] += 1
        elif name.startswith(AVX2):
            kernels["avx2"] += 1
            if avx512:
                problems.append(f"{path}: {demangle(name)}: AVX-512 instruction in the avx2 variant: "
                                f"{' '.join(avx512[0])}")
        else:
            problems.append(f"{path}: {demangle(name)}: {len(wide)} AVX instruction(s) outside the wide kernels, "
                            f"e.g. {' '.join(wide[0])}")
    if kernels["avx512"] == 0 and kernels["avx2"] == 0:
        problems.append(f"{path}: no wide kernel found (stripped, or not linked with sidiff::simd): nothing checked")
    return problems


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objdump", default="objdump")
    ap.add_argument("programs", nargs="+")
    args = ap.parse_args()
    problems = []
    for p in args.programs:
        problems += check(args.objdump, p)
    for p in problems:
        print(p)
    if not problems:
        print(f"{len(args.programs)} programs: wide instructions only in sidiff::simd::avx2/avx512")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
