# SPDX-License-Identifier: MIT
"""The BLAS kernels of a lab process: the same on every CPU of an architecture.

OpenBLAS, NumPy's and SciPy's BLAS and LAPACK on Debian (and inside the wheels of the peers' virtual
environment), is built for every CPU and picks its kernels by the CPU it runs on: Haswell's on one
x86-64 machine, SkylakeX's or Zen's on another. Their sums run in other orders, so a Riccati
solution, a tiny matrix product or a peer's Kalman filter differ in their last bits, and a tuner that
compares such numbers can take another path: the lab's rows would depend on the machine, not only on
evaluation counts, seeds and the inputs' bits. As Intel's MKL does with ``MKL_CBWR=COMPATIBLE``, the lab
asks OpenBLAS for its oldest kernels of the architecture (``OPENBLAS_CORETYPE``: Prescott on x86-64,
ARMV8 on aarch64), which every CPU of it runs alike.

:func:`pin` does that when the package is imported, before NumPy is (``python3 -m sidiff_lab`` imports
the package first); every process the lab starts inherits the setting, the peers' included. It cannot
act once OpenBLAS is loaded: :func:`active` reports the kernels a process really uses, and every
published table names them (:func:`sidiff_lab.machine.provenance`). ``SIDIFF_LAB_BLAS=native`` leaves
OpenBLAS to its own choice (or to ``OPENBLAS_CORETYPE`` as set by the caller).

This module imports nothing but the standard library: it runs before NumPy is loaded.
"""

from __future__ import annotations

import ctypes
import os
import platform
import re
import sys
from typing import Optional

__all__ = ["OLDEST", "active", "pin", "pinned_core"]

#: OpenBLAS's oldest kernels per architecture (``platform.machine()``): every CPU of it runs them.
OLDEST = {"x86_64": "Prescott", "AMD64": "Prescott", "aarch64": "ARMV8", "arm64": "ARMV8"}


def pinned_core() -> Optional[str]:
    """The kernels the lab asks OpenBLAS for on this architecture, or None (the choice left to OpenBLAS).

    Returns
    -------
    str or None
        :data:`OLDEST`'s entry for this architecture; None where it has none or ``SIDIFF_LAB_BLAS`` is
        ``native``.
    """
    if os.environ.get("SIDIFF_LAB_BLAS", "").strip().lower() == "native":
        return None
    return OLDEST.get(platform.machine())


def pin() -> bool:
    """Set ``OPENBLAS_CORETYPE`` to :func:`pinned_core` for this process and those it starts.

    Returns
    -------
    bool
        True when set in time (NumPy not yet imported), False when there is nothing to pin or NumPy
        (and with it OpenBLAS) was loaded before: then the kernels are those already chosen, as
        :func:`active` tells.
    """
    core = pinned_core()
    if core is None:
        return False
    os.environ["OPENBLAS_CORETYPE"] = core     # read by OpenBLAS when it is loaded, in each new process
    return "numpy" not in sys.modules


def active() -> str:
    """The BLAS kernels this process runs: OpenBLAS's core name, as OpenBLAS reports it.

    Returns
    -------
    str
        ``OpenBLAS <version> <core>`` for each OpenBLAS loaded (NumPy's, and another's if a package
        brought its own), or ``not OpenBLAS`` when none is (a BLAS that does not pick kernels by CPU, or
        NumPy not loaded).
    """
    try:
        with open(f"/proc/{os.getpid()}/maps", encoding="utf-8", errors="replace") as fh:
            paths = sorted({m.group(0) for m in re.finditer(r"/\S*openblas\S*\.so[\w.]*", fh.read())})
    except OSError:
        paths = []
    found = []
    for path in paths:
        try:
            lib = ctypes.CDLL(path)                # already loaded: the same library, not a second copy
        except OSError:
            continue
        for prefix in ("", "scipy_"):             # Debian's name; the scipy-openblas wheels' prefix
            get_core = getattr(lib, f"{prefix}openblas_get_corename", None)
            if get_core is None:
                continue
            get_core.restype = ctypes.c_char_p
            get_config = getattr(lib, f"{prefix}openblas_get_config")
            get_config.restype = ctypes.c_char_p
            version = re.search(r"OpenBLAS (\S+)", get_config().decode(errors="replace"))
            found.append(f"OpenBLAS {version.group(1) if version else ''} {get_core().decode()}".replace("  ", " "))
            break
    return ", ".join(dict.fromkeys(found)) or "not OpenBLAS"
