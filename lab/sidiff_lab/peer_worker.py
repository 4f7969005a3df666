# SPDX-License-Identifier: MIT
"""The peer libraries (pynumdiff, derivative, filterpy, pykalman, OneEuroFilter) behind a pipe, in their own interpreter.

A standalone script: it imports the standard library, NumPy and the peer
packages (and SciPy, which they need), never ``sidiff``. The comparison lab
(:mod:`sidiff_lab.peers`) runs it with the interpreter of the peers' virtual
environment (``.venv-peers``, made by ``make compare``)::

    .venv-peers/bin/python -I peer_worker.py

so that the peers get the NumPy and SciPy they ask for (pynumdiff 0.3 needs
NumPy 2, SciPy >= 1.15) while the lab keeps Debian's. Importing this module
has no side effect: the lab imports it for :func:`read_message`,
:func:`write_message` and :func:`to_next`.

Protocol (version :data:`PROTOCOL`)
-----------------------------------
Every message, both ways, is a 4-byte little-endian unsigned length, that
many bytes of a UTF-8 JSON object (the header), then the arrays the header
lists: ``header["arrays"]`` is the list of their lengths, and each array
follows as raw little-endian float64 bytes (8 bytes a sample). No pickle: the
two interpreters need not share a NumPy major version. Requests (``op``):

``hello`` (optional ``h``, default 0.2 s)
    ``{"ok": true, "protocol", "pid", "python", "numpy", "versions",
    "failed", "notes", "methods"}``: ``versions`` maps each imported peer
    package to its version, ``failed`` each package that did not import to
    the reason, ``notes`` the methods left out; ``methods`` lists the
    available methods, each with ``name``, ``family`` (``pynumdiff``,
    ``derivative``, ``filterpy``, ``pykalman``, ``oneeuro`` or
    ``selftest``), ``causal``, ``library``, ``note``, and
    its ``space`` (``name``, ``low``, ``high``, ``log``, ``integer``) and
    ``defaults`` for the request's ``h``.
``describe`` (``name``, ``h``)
    ``{"ok": true, "space", "defaults"}`` for that sampling period.
``run`` (``name``, ``h``, ``params``; one array: the samples y)
    ``{"ok": true, "seconds"}`` and two arrays, velocity and acceleration
    aligned on t_{k+1}; ``seconds`` is the wall time of the method's call in
    the worker (decoding and encoding excluded). Missing parameters take
    their default.
``sleep`` (``seconds``)
    Sleeps, then ``{"ok": true}`` (for the tests of interrupted calls).
``quit``
    ``{"ok": true}``, then the worker exits.

Any exception inside a request gives ``{"ok": false, "error": {"type",
"message"}}`` (one line) and the worker serves the next request. It exits on
``quit``, at the end of its input (the lab closed the pipe or died), or on a
malformed message (exit status 2).

Conventions (those of :mod:`sidiff_lab.methods`)
------------------------------------------------
- Offline methods estimate at the sample times t_k; :func:`to_next` hands on
  the value at t_{k+1} (index k+1) and extrapolates the last one linearly.
- Methods that give only a first derivative get the acceleration by applying
  the same method to their own velocity; the parameters whose meaning depends
  on the signal's scale (spline smoothing, Kalman ratio, TV weight) have a
  separately tuned second-pass value (``s2``, ``alpha2``, ``gamma2``).
- The causal forward Kalman filters (pynumdiff's, filterpy's, its IMM,
  pykalman's) give their one-step prediction x̂_{k+1|k}; the 1€ filter's
  velocity is the backward difference of its output (it lags half a
  sample more).
- The filters users tune from the record itself (``filterpy-kalman-likelihood``,
  ``filterpy-imm-likelihood``, ``pykalman-em``, ``oneeuro-auto``) and the
  1€ filter's defaults (``oneeuro-default``) have no parameter for the lab
  to tune; each call tunes on the record it is given, inside the call.
- NaN samples (dropouts): the causal Kalman filters skip the measurement
  update (predict only), the 1€ filter holds its output; pynumdiff's Kalman smoother and spline, which
  handle missing data themselves, get them as they are; every other method
  gets them filled by linear interpolation over the sample index (leading and
  trailing ones: the nearest sample) before the call (:func:`fill_nan`).
"""

from __future__ import annotations

import json
import math
import os
import platform
import signal
import struct
import sys
import time
import warnings
from dataclasses import dataclass
from typing import IO, Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

__all__ = ["PROTOCOL", "ProtocolError", "ParamSpec", "Adapter", "read_message", "write_message",
           "to_next", "fill_nan", "noise_std", "likelihood_search", "filterpy_run", "concentrated",
           "filterpy_likelihood_s", "imm_run",
           "pykalman_run", "one_euro_auto", "one_euro_pass", "load_adapters", "serve", "main"]

#: Version of the protocol (``hello`` returns it).
PROTOCOL = 1
#: Largest header accepted [bytes].
MAX_HEADER = 1 << 24
#: Largest array accepted [samples].
MAX_SAMPLES = 1 << 28

_LENGTH = struct.Struct("<I")
_WIRE = np.dtype("<f8")

FloatArray = NDArray[np.float64]
#: ``estimate(y, h, params) -> (velocity, acceleration)`` aligned on t_{k+1}.
Estimate = Callable[[FloatArray, float, Dict[str, float]], Tuple[FloatArray, FloatArray]]


class ProtocolError(Exception):
    """A malformed or truncated message: the stream can no longer be trusted."""


# ---------------------------------------------------------------------------
# Framing
# ---------------------------------------------------------------------------

def _read_exact(stream: IO[bytes], n: int) -> bytes:
    data = stream.read(n) if n else b""
    if data is None:
        raise ProtocolError("non-blocking stream")
    while len(data) < n:   # a buffered reader returns short only at the end of the stream
        more = stream.read(n - len(data))
        if not more:
            break
        data += more
    return data


def read_message(stream: IO[bytes]) -> Tuple[Dict[str, Any], List[FloatArray]]:
    """Read one message: the JSON header and the float64 arrays it lists.

    Parameters
    ----------
    stream : binary file
        The stream (blocking).

    Returns
    -------
    header : dict of str to object
        The JSON header (without its ``arrays`` entry).
    arrays : list of numpy.ndarray of float64
        The arrays, in order (native byte order, writable).

    Raises
    ------
    EOFError
        The stream ended before the first byte of the message.
    ProtocolError
        The message is truncated or malformed.
    """
    raw = _read_exact(stream, _LENGTH.size)
    if not raw:
        raise EOFError("end of stream")
    if len(raw) < _LENGTH.size:
        raise ProtocolError("truncated length prefix")
    (size,) = _LENGTH.unpack(raw)
    if size > MAX_HEADER:
        raise ProtocolError(f"header of {size} bytes")
    body = _read_exact(stream, size)
    if len(body) < size:
        raise ProtocolError("truncated header")
    try:
        header = json.loads(body.decode("utf-8"))
    except ValueError as exc:
        raise ProtocolError(f"header is not JSON: {exc}") from exc
    if not isinstance(header, dict):
        raise ProtocolError("header is not a JSON object")
    lengths = header.pop("arrays", [])
    if not isinstance(lengths, list) or not all(isinstance(n, int) and 0 <= n <= MAX_SAMPLES for n in lengths):
        raise ProtocolError(f"bad array lengths {lengths!r}")
    arrays: List[FloatArray] = []
    for n in lengths:
        data = _read_exact(stream, n * _WIRE.itemsize)
        if len(data) < n * _WIRE.itemsize:
            raise ProtocolError("truncated array")
        arrays.append(np.frombuffer(data, dtype=_WIRE).astype(np.float64))   # astype copies: writable, native
    return header, arrays


def write_message(stream: IO[bytes], header: Dict[str, Any], arrays: Sequence[FloatArray] = ()) -> None:
    """Write one message (one ``write`` call, then ``flush``).

    Parameters
    ----------
    stream : binary file
        The stream.
    header : dict of str to object
        The JSON header (its ``arrays`` entry is set here).
    arrays : sequence of numpy.ndarray, optional
        The arrays, sent as little-endian float64 (flattened).
    """
    wire = [np.ascontiguousarray(a, dtype=_WIRE).reshape(-1) for a in arrays]
    head = dict(header)
    head["arrays"] = [int(a.size) for a in wire]
    body = json.dumps(head, separators=(",", ":")).encode("utf-8")
    stream.write(b"".join([_LENGTH.pack(len(body)), body] + [a.tobytes() for a in wire]))
    stream.flush()


# ---------------------------------------------------------------------------
# Shared helpers
# ---------------------------------------------------------------------------

def to_next(d: FloatArray) -> FloatArray:
    """An offline estimate at t_k, k = 0 … n−1, moved to t_{k+1} (the last one extrapolated linearly).

    Parameters
    ----------
    d : numpy.ndarray
        Estimates at the sample times.

    Returns
    -------
    numpy.ndarray of float64
        ``out[k] = d[k+1]``, ``out[n−1] = 2 d[n−1] − d[n−2]``.
    """
    d = np.asarray(d, dtype=np.float64).reshape(-1)
    out = np.empty_like(d)
    out[:-1] = d[1:]
    out[-1] = 2.0 * d[-1] - d[-2] if d.size > 1 else d[-1]
    return out


def fill_nan(y: FloatArray) -> FloatArray:
    """NaN samples filled by linear interpolation over the sample index.

    Leading and trailing NaNs take the nearest sample's value.

    Parameters
    ----------
    y : numpy.ndarray of float64
        The samples, NaN where one is missing.

    Returns
    -------
    numpy.ndarray of float64
        ``y`` itself when it has no NaN, else a filled copy.
    """
    missing = np.isnan(y)
    if not missing.any():
        return y
    if missing.all():
        raise ValueError("every sample is NaN")
    idx = np.arange(y.shape[0], dtype=np.float64)
    out = y.copy()
    out[missing] = np.interp(idx[missing], idx[~missing], y[~missing])
    return out


def _odd(v: float) -> int:
    n = int(round(v))
    return n if n % 2 else n + 1


def _pass(params: Dict[str, float], key: str, which: int) -> float:
    """The parameter ``key`` of pass 1 (position) or its ``key2`` of pass 2 (velocity)."""
    return float(params[key if which == 1 else f"{key}2"])


# ---------------------------------------------------------------------------
# Adapters
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class ParamSpec:
    """One tuned parameter, as :class:`sidiff.tuning.method.Param` has it.

    Attributes
    ----------
    name : str
        Name of the parameter.
    low, high : float
        Bounds.
    log : bool, optional
        Search in log10.
    integer : bool, optional
        Round to an integer.
    """

    name: str
    low: float
    high: float
    log: bool = False
    integer: bool = False

    def as_dict(self) -> Dict[str, Any]:
        """The JSON form.

        Returns
        -------
        dict of str to object
            ``name``, ``low``, ``high``, ``log``, ``integer``.
        """
        return {"name": self.name, "low": float(self.low), "high": float(self.high),
                "log": bool(self.log), "integer": bool(self.integer)}


def _fixed(*params: ParamSpec) -> Callable[[float], Tuple[ParamSpec, ...]]:
    return lambda h: params


def _const(**values: float) -> Callable[[float], Dict[str, float]]:
    return lambda h: dict(values)


@dataclass(frozen=True)
class Adapter:
    """One peer method as the worker serves it.

    Attributes
    ----------
    name, family : str
        Name of the method in the lab's tables; ``pynumdiff``, ``derivative``, ``filterpy``, ``pykalman``, ``oneeuro`` or ``selftest``.
    causal : bool
        The estimate after sample k uses samples 0 … k only.
    library, note : str
        The implementing library and its version; one line for the report.
    space : callable
        ``space(h)``: the tuned parameters for sampling period h.
    default : callable
        ``default(h)``: the default parameters for sampling period h.
    estimate : callable
        ``estimate(y, h, params) -> (velocity, acceleration)`` aligned on t_{k+1}.
    """

    name: str
    family: str
    causal: bool
    library: str
    note: str
    space: Callable[[float], Tuple[ParamSpec, ...]]
    default: Callable[[float], Dict[str, float]]
    estimate: Estimate

    def describe(self, h: float) -> Dict[str, Any]:
        """Parameter space and defaults for sampling period ``h`` (JSON form).

        Parameters
        ----------
        h : float
            Sampling period [s] the space is for.

        Returns
        -------
        dict of str to object
            ``space`` (list of parameter dicts) and ``defaults``.
        """
        return {"space": [p.as_dict() for p in self.space(h)],
                "defaults": {k: float(v) for k, v in self.default(h).items()}}

    def info(self, h: float) -> Dict[str, Any]:
        """The entry of ``hello``'s method list, with space and defaults for ``h``.

        Parameters
        ----------
        h : float
            Sampling period [s] of the space and defaults listed.

        Returns
        -------
        dict of str to object
            ``name``, ``family``, ``causal``, ``library``, ``note``, ``space``, ``defaults``.
        """
        out: Dict[str, Any] = {"name": self.name, "family": self.family, "causal": self.causal,
                               "library": self.library, "note": self.note}
        out.update(self.describe(h))
        return out

    def run(self, y: FloatArray, h: float, params: Dict[str, float]) -> Tuple[FloatArray, FloatArray]:
        """(velocity, acceleration) of the samples y, aligned on t_{k+1}.

        Parameters
        ----------
        y : numpy.ndarray of float64
            The samples (NaN: missing).
        h : float
            Sampling period [s].
        params : dict of str to float
            Parameters; the missing ones take their default.

        Returns
        -------
        tuple of numpy.ndarray of float64
            Velocity and acceleration, one per sample.
        """
        if y.ndim != 1 or y.shape[0] < 3:
            raise ValueError(f"need a 1-D record of at least 3 samples, got shape {y.shape}")
        if not h > 0.0:
            raise ValueError(f"sampling period must be > 0, got {h}")
        full = self.default(h)
        unknown = sorted(set(params) - set(full))
        if unknown:
            raise KeyError(f"unknown parameters for {self.name}: {', '.join(unknown)}")
        full.update({k: float(v) for k, v in params.items()})
        v, a = self.estimate(y, float(h), full)
        v = np.asarray(v, dtype=np.float64).reshape(-1)
        a = np.asarray(a, dtype=np.float64).reshape(-1)
        if v.shape != y.shape or a.shape != y.shape:
            raise ValueError(f"{self.name} returned shapes {v.shape}, {a.shape} for {y.shape}")
        return v, a


_TWICE = "offline; acceleration = the same method applied to its velocity"
_FILLED = "NaN samples filled by linear interpolation before the call"


def _twice(first: Callable[[FloatArray, float, Dict[str, float], int], Any], fill: bool = True) -> Estimate:
    """An estimate from a first-derivative function ``first(x, h, params, pass)``: applied to y, then to v."""
    def estimate(y: FloatArray, h: float, p: Dict[str, float]) -> Tuple[FloatArray, FloatArray]:
        x = fill_nan(y) if fill else y
        v = np.asarray(first(x, h, p, 1), dtype=np.float64).reshape(-1)
        a = np.asarray(first(v, h, p, 2), dtype=np.float64).reshape(-1)
        return to_next(v), to_next(a)
    return estimate


def _central(x: FloatArray, h: float, k: int) -> FloatArray:
    """Central difference of half-width k (shrunk near the ends; one-sided at the end points)."""
    n = x.shape[0]
    d = np.empty(n)
    d[0] = (x[1] - x[0]) / h
    d[n - 1] = (x[n - 1] - x[n - 2]) / h
    for i in range(1, n - 1):
        j = min(k, i, n - 1 - i)
        d[i] = (x[i + j] - x[i - j]) / (2 * j * h)
    return d


def _selftest() -> Adapter:
    def estimate(y: FloatArray, h: float, p: Dict[str, float]) -> Tuple[FloatArray, FloatArray]:
        k = int(round(p["k"]))
        if k < 1:
            raise ValueError(f"k must be >= 1, got {k}")
        v = _central(fill_nan(y), h, k)
        return to_next(v), to_next(_central(v, h, k))

    return Adapter("selftest-central", "selftest", False, f"NumPy {np.__version__} (peer worker)",
                   "not a peer: the worker's own central differences (half-width k, shrunk near the ends), "
                   "applied twice, for testing the bridge; " + _TWICE + "; " + _FILLED,
                   _fixed(ParamSpec("k", 1, 8, integer=True)), _const(k=1.0), estimate)


def _import_pynumdiff() -> Any:
    import pynumdiff
    return pynumdiff


def _import_derivative() -> Any:
    import derivative
    return derivative


def _import_filterpy() -> Any:
    import filterpy.common
    import filterpy.kalman
    return filterpy


def _import_pykalman() -> Any:
    import pykalman
    return pykalman


def _import_oneeuro() -> Any:
    import OneEuroFilter
    return OneEuroFilter


def _package(name: str, load: Callable[[], Any], versions: Dict[str, str],
             failed: Dict[str, str]) -> Optional[Tuple[Any, str]]:
    """(the package ``load`` imports, "name version"), its version recorded; ``None``, the reason recorded,
    when it does not import (its warnings silenced: pynumdiff's "install CVXPY", for methods not used here)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            module = load()
    except Exception as exc:
        failed[name] = f"{type(exc).__name__}: {_line(exc)}"
        return None
    version = str(getattr(module, "__version__", "") or _versions_of(name).get(name, "?"))
    versions[name] = version
    return module, f"{name} {version}"


def _pynumdiff(versions: Dict[str, str], failed: Dict[str, str], notes: List[str]) -> List[Adapter]:
    got = _package("pynumdiff", _import_pynumdiff, versions, failed)
    if got is None:
        return []
    pnd, lib = got
    if not hasattr(pnd, "tvrdiff"):
        notes.append("pynumdiff: tvrdiff, smooth_acceleration, robustdiff and lineardiff need CVXPY, which is not "
                     "installed in the peer environment: not compared")
    out: List[Adapter] = []

    def have(*names: str) -> bool:
        missing = [n for n in names if not hasattr(pnd, n)]
        if missing:
            notes.append(f"{lib}: no {', '.join(missing)} (API changed?): its method was not run")
        return not missing

    if have("finitediff"):
        out.append(Adapter(
            "pynumdiff-finitediff", "pynumdiff", False, lib,
            "centred 2nd-order differences, iterated differentiate/integrate smoothing (finitediff order=2); "
            + _TWICE + "; " + _FILLED,
            _fixed(ParamSpec("num_iterations", 1, 64, log=True, integer=True)), _const(num_iterations=1.0),
            _twice(lambda x, h, p, w: pnd.finitediff(x, h, num_iterations=int(round(p["num_iterations"])),
                                                     order=2)[1])))
    if have("savgoldiff"):
        out.append(Adapter(
            "pynumdiff-savgoldiff", "pynumdiff", False, lib,
            "Savitzky–Golay (scipy) + Gaussian smoothing of the derivative; windows made odd; "
            + _TWICE + "; " + _FILLED,
            _fixed(ParamSpec("degree", 1, 5, integer=True), ParamSpec("window_size", 5, 401, log=True, integer=True),
                   ParamSpec("smoothing_win", 1, 401, log=True, integer=True)),
            _const(degree=3.0, window_size=21.0, smoothing_win=21.0),
            _twice(lambda x, h, p, w: pnd.savgoldiff(x, h, degree=int(round(p["degree"])),
                                                     window_size=_odd(p["window_size"]),
                                                     smoothing_win=_odd(p["smoothing_win"]))[1])))
    if have("butterdiff"):
        out.append(Adapter(
            "pynumdiff-butterdiff", "pynumdiff", False, lib,
            "zero-phase Butterworth (sosfiltfilt) + centred differences; cutoff as a fraction of Nyquist; "
            + _TWICE + "; " + _FILLED,
            _fixed(ParamSpec("filter_order", 1, 6, integer=True), ParamSpec("cutoff_freq", 1e-3, 0.99, log=True)),
            _const(filter_order=2.0, cutoff_freq=0.1),
            _twice(lambda x, h, p, w: pnd.butterdiff(x, h, filter_order=int(round(p["filter_order"])),
                                                     cutoff_freq=float(p["cutoff_freq"]))[1])))
    if have("splinediff"):
        out.append(Adapter(
            "pynumdiff-splinediff", "pynumdiff", False, lib,
            "smoothing cubic spline (scipy make_splrep); s = residual budget in units of N σ̂² (σ̂: pynumdiff's "
            "robust noise estimate), s for the position, s2 for the velocity pass; " + _TWICE
            + "; NaN samples left to pynumdiff (excluded from the fit)",
            _fixed(ParamSpec("s", 1e-3, 1e3, log=True), ParamSpec("s2", 1e-3, 1e3, log=True)),
            _const(s=1.0, s2=1.0),
            _twice(lambda x, h, p, w: pnd.splinediff(x, h, degree=3, s=_pass(p, "s", w))[1], fill=False)))
    if have("kalman_filter", "rts_smooth"):
        out += _pynumdiff_kalman(pnd, lib)
    if have("iterative_velocity"):
        out.append(Adapter(
            "pynumdiff-tv-iterative", "pynumdiff", False, lib,
            "total-variation regularised derivative (Chartrand's iterative scheme, scale='large', no CVXPY); "
            "gamma for the position, gamma2 for the velocity pass; " + _TWICE + "; " + _FILLED,
            _fixed(ParamSpec("gamma", 1e-8, 10.0, log=True), ParamSpec("gamma2", 1e-8, 10.0, log=True),
                   ParamSpec("num_iterations", 1, 10, integer=True)),
            _const(gamma=1e-3, gamma2=1e-3, num_iterations=2.0),
            _twice(lambda x, h, p, w: pnd.iterative_velocity(
                x, h, num_iterations=int(round(p["num_iterations"])), gamma=_pass(p, "gamma", w),
                cg_maxiter=200, scale="large")[1])))
    return out


def _ca_model(h: float, log_qr: float) -> Tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """Constant-acceleration model (A, Q, C, R, P0), discretised as pynumdiff.rtsdiff(order=2) does."""
    from scipy.linalg import expm
    order = 2
    q = 10.0 ** int(log_qr / 2)
    r = q / 10.0 ** log_qr
    A_c = np.diag(np.ones(order), 1)
    Q_c = np.zeros(A_c.shape)
    Q_c[-1, -1] = q
    M = np.block([[A_c, Q_c], [np.zeros(A_c.shape), -A_c.T]])
    eM = np.asarray(expm(M * h), dtype=np.float64)
    A_d = eM[:order + 1, :order + 1]
    Q_d = eM[:order + 1, order + 1:] @ A_d.T
    C = np.zeros((1, order + 1))
    C[0, 0] = 1.0
    return A_d, Q_d, C, np.array([[r]]), 100.0 * np.eye(order + 1)


def _pynumdiff_kalman(pnd: Any, lib: str) -> List[Adapter]:
    space = _fixed(ParamSpec("log_qr", -4.0, 24.0))
    default = _const(log_qr=8.0)

    def x0(y: FloatArray) -> FloatArray:
        out = np.zeros(3)
        if not np.isnan(y[0]):
            out[0] = y[0]               # as rtsdiff: the first sample, if there is one
        return out

    def rts(y: FloatArray, h: float, p: Dict[str, float]) -> Tuple[FloatArray, FloatArray]:
        A, Q, C, R, P0 = _ca_model(h, float(p["log_qr"]))
        pre, post, P_pre, P_post = pnd.kalman_filter(y, x0(y), P0, A, Q, C, R)
        xs = np.asarray(pnd.rts_smooth(A, pre, post, P_pre, P_post, compute_P_smooth=False))
        return to_next(xs[:, 1]), to_next(xs[:, 2])

    def kf(y: FloatArray, h: float, p: Dict[str, float]) -> Tuple[FloatArray, FloatArray]:
        A, Q, C, R, P0 = _ca_model(h, float(p["log_qr"]))
        post = np.asarray(pnd.kalman_filter(y, x0(y), P0, A, Q, C, R, save_P=False))
        pred = post @ A.T                     # x̂_{k+1|k}: the estimate for t_{k+1}
        return np.ascontiguousarray(pred[:, 1]), np.ascontiguousarray(pred[:, 2])

    return [
        Adapter("pynumdiff-kalman-rts", "pynumdiff", False, lib,
                "constant-acceleration Kalman filter + RTS smoother (pynumdiff.kalman_filter, rts_smooth; model "
                "and P0 as rtsdiff(order=2), whose velocity it reproduces, acceleration from the third state); "
                "log_qr = log10(q/r); offline; NaN samples left to pynumdiff (no measurement update)",
                space, default, rts),
        Adapter("pynumdiff-kalman-filter", "pynumdiff", True, lib,
                "constant-acceleration Kalman filter, forward pass only (pynumdiff.kalman_filter, model as "
                "rtsdiff(order=2)), one-step prediction x̂_{k+1|k}; causal; a NaN sample: predict only",
                space, default, kf),
    ]


def _derivative(versions: Dict[str, str], failed: Dict[str, str], notes: List[str]) -> List[Adapter]:
    got = _package("derivative", _import_derivative, versions, failed)
    if got is None:
        return []
    dv, lib = got
    missing = [n for n in ("FiniteDifference", "SavitzkyGolay", "Spline", "Kalman", "TrendFiltered")
               if not hasattr(dv, n)]
    if missing:
        notes.append(f"{lib}: no {', '.join(missing)} (API changed?): those methods were not run")

    def bind(make: Callable[[Dict[str, float], int], Any]) -> Estimate:
        def estimate(y: FloatArray, h: float, p: Dict[str, float]) -> Tuple[FloatArray, FloatArray]:
            x = fill_nan(y)
            t = np.arange(x.shape[0]) * h
            v = np.asarray(make(p, 1).d(x, t), dtype=np.float64).reshape(-1)
            a = np.asarray(make(p, 2).d(v, t), dtype=np.float64).reshape(-1)
            return to_next(v), to_next(a)
        return estimate

    tail = "; " + _TWICE + "; " + _FILLED

    def offline(cls: str, note: str, space: Tuple[ParamSpec, ...], defaults: Dict[str, float],
                make: Callable[[Dict[str, float], int], Any]) -> Tuple[str, Adapter]:
        """derivative's class ``cls`` as an offline method ``derivative-<cls>``, applied twice."""
        return cls, Adapter(f"derivative-{cls.lower()}", "derivative", False, lib, note + tail, _fixed(*space),
                            _const(**defaults), bind(make))

    def rounded(p: Dict[str, float], key: str) -> int:
        return int(round(p[key]))

    candidates = [
        offline("FiniteDifference", "symmetric finite difference through 2k+1 points",
                (ParamSpec("k", 1, 50, log=True, integer=True),), {"k": 1.0},
                lambda p, w: dv.FiniteDifference(k=rounded(p, "k"))),
        offline("SavitzkyGolay", "local least-squares polynomial on ±half_window samples",
                (ParamSpec("order", 1, 4, integer=True), ParamSpec("half_window", 2, 200, log=True, integer=True)),
                {"order": 2.0, "half_window": 10.0},
                lambda p, w: dv.SavitzkyGolay(order=rounded(p, "order"), left=rounded(p, "half_window"),
                                              right=rounded(p, "half_window"), iwindow=True)),
        offline("Spline", "smoothing cubic spline (scipy splrep, absolute s); s for the position, s2 for the "
                "velocity pass", (ParamSpec("s", 1e-16, 1.0, log=True), ParamSpec("s2", 1e-12, 1e3, log=True)),
                {"s": 1e-6, "s2": 1e-3}, lambda p, w: dv.Spline(s=_pass(p, "s", w))),
        offline("Kalman", "Kalman smoother (dense global solve); alpha for the position, alpha2 for the velocity "
                "pass", (ParamSpec("alpha", 1e-12, 1e6, log=True), ParamSpec("alpha2", 1e-12, 1e6, log=True)),
                {"alpha": 1e-4, "alpha2": 1e-2}, lambda p, w: dv.Kalman(alpha=_pass(p, "alpha", w))),
        offline("TrendFiltered", "trend filtering (sklearn Lasso, max_iter 1000)",
                (ParamSpec("order", 0, 2, integer=True), ParamSpec("alpha", 1e-10, 1e2, log=True)),
                {"order": 1.0, "alpha": 1e-4},
                lambda p, w: dv.TrendFiltered(order=rounded(p, "order"), alpha=float(p["alpha"]), max_iter=1000)),
    ]
    return [adapter for cls, adapter in candidates if hasattr(dv, cls)]


# ---------------------------------------------------------------------------
# The filters users pick: filterpy's Kalman filter and IMM, pykalman's EM, the 1€ filter
# ---------------------------------------------------------------------------
# Each is causal (a filter: the estimate after sample k uses samples 0 … k) and comes twice or thrice:
# tuned the way its users tune it, from the record alone (no parameter for the lab to tune: the tuning
# runs inside each call, on the record given, and its time is the call's), and with parameters the
# lab tunes against the truth (oracle). The self-tuned ones see the whole record to choose their
# parameters (as a user tunes on a recording), then filter it causally.

#: The search of the process noise: s = log10(q h⁴ / R) on a grid of this step over [LOW, HIGH], then
#: a bounded Brent search within one grid step of the grid's best.
LIKELIHOOD_LOW, LIKELIHOOD_HIGH, LIKELIHOOD_STEP = -14.0, 6.0, 2.0
#: The IMM's models: process noise 10^±IMM_SPREAD around the centre, staying probability IMM_STAY.
IMM_SPREAD = 1.0
IMM_STAY = 0.97
#: pykalman's EM iterations (its documentation's example uses 5).
EM_ITERATIONS = 5
#: The 1€ filter's defaults (its package's): min cut-off 1 Hz, β = 0, derivative cut-off 1 Hz.
ONE_EURO_DEFAULTS = {"mincutoff": 1.0, "beta": 0.0, "dcutoff": 1.0}


def noise_std(y: FloatArray) -> float:
    """The position noise's σ from the record alone: the MAD of its third differences (NaN skipped).

    σ̂ = 1.4826 · median|Δ³y − median Δ³y| / √20 (Δ³ of white noise has variance 20σ²). Where most
    third differences are 0 (quantised standstills), the plain standard deviation of Δ³y / √20; never
    below 1e-12 of the record's largest |y| (and 1e-15), so that a noise-free record still gives an R > 0.

    Parameters
    ----------
    y : numpy.ndarray of float64
        The record, NaN where a sample is missing.

    Returns
    -------
    float
        σ̂ (> 0).
    """
    x = y[np.isfinite(y)]
    floor = 1e-12 * float(np.max(np.abs(x))) + 1e-15 if x.size else 1e-15
    if x.size < 8:
        return floor
    d3 = np.diff(x, 3)
    mad = float(np.median(np.abs(d3 - np.median(d3))))
    sigma = 1.4826 * mad / math.sqrt(20.0) if mad > 0 else float(np.std(d3)) / math.sqrt(20.0)
    return max(sigma, floor)


def likelihood_search(nll: Callable[[float], float], low: float = LIKELIHOOD_LOW, high: float = LIKELIHOOD_HIGH,
                      step: float = LIKELIHOOD_STEP) -> float:
    """The minimiser of ``nll`` over [low, high]: the best point of a grid of ``step``, then SciPy's bounded
    Brent search (``minimize_scalar``, xatol 0.02) within one step of it, as a user writes it.

    Parameters
    ----------
    nll : callable
        The negative log-likelihood of a parameter (NaN or inf: worst).
    low, high, step : float, optional
        The range and the grid's step.

    Returns
    -------
    float
        The parameter.
    """
    from scipy.optimize import minimize_scalar

    def f(s: float) -> float:
        v = float(nll(float(s)))
        return v if math.isfinite(v) else math.inf

    grid = np.arange(low, high + 0.5 * step, step)
    values = [f(float(g)) for g in grid]
    best = float(grid[int(np.argmin(values))])
    res = minimize_scalar(f, bounds=(max(low, best - step), min(high, best + step)), method="bounded",
                          options={"xatol": 0.02})
    return float(res.x) if float(res.fun) <= min(values) else best


def _ca_matrices(h: float) -> Tuple[FloatArray, FloatArray, FloatArray]:
    """Constant-acceleration transition F, observation H and the white-noise shape of Q for variance 1
    (filterpy's ``Q_discrete_white_noise(3, h, 1)``: the acceleration's increment per step of variance 1)."""
    F = np.array([[1.0, h, 0.5 * h * h], [0.0, 1.0, h], [0.0, 0.0, 1.0]])
    H = np.array([[1.0, 0.0, 0.0]])
    g = np.array([[0.5 * h * h], [h], [1.0]])
    return F, H, g @ g.T


def _start(y: FloatArray, r: float, h: float) -> Tuple[FloatArray, FloatArray]:
    """The filters' prior at t_0: the first finite sample, at rest; P0 = diag(c², (cω)², (cω²)²), c the
    record's standard deviation (at least √R), ω = 2π/(20h): a motion of the record's size at a twentieth
    of the sampling rate is within one standard deviation of the prior."""
    finite = y[np.isfinite(y)]
    y0 = float(finite[0]) if finite.size else 0.0
    scale = max(float(np.std(finite)) if finite.size else 0.0, math.sqrt(r))
    w = 2.0 * math.pi / (20.0 * h)
    return np.array([y0, 0.0, 0.0]), np.diag([scale ** 2, (scale * w) ** 2, (scale * w * w) ** 2])


def _q_of(s: float, r: float, h: float) -> float:
    """The variance q of Q = q·(white-noise shape) for s = log10(q h⁴ / R)."""
    return float(r * 10.0 ** s / h ** 4)


def filterpy_run(kf_class: Any, y: FloatArray, h: float, q: float, r: float,
                 q_shape: Optional[FloatArray] = None) -> Tuple[FloatArray, FloatArray, float, float]:
    """filterpy's ``KalmanFilter`` (class ``kf_class``), constant acceleration, over the record: the one-step
    predictions x̂_{k+1|k} (velocity, acceleration) and the log-likelihood of the innovations.

    The loop a filterpy user writes: ``update(z)`` (skipped for a NaN sample), ``predict()``, the prior
    ``kf.x`` is the estimate for t_{k+1}. The log-likelihood is Σ log N(kf.y; 0, kf.S) over the updates,
    what ``kf.log_likelihood`` returns after each (computed here from ``kf.y`` and ``kf.S``: the same
    value, without SciPy's ``multivariate_normal`` per sample).

    Parameters
    ----------
    kf_class : type
        ``filterpy.kalman.KalmanFilter`` (or a stand-in with its interface).
    y : numpy.ndarray of float64
        The samples.
    h, q, r : float
        Sampling period [s], process noise variance, measurement noise variance.
    q_shape : numpy.ndarray, optional
        Q for q = 1 (default: the white-noise shape of :func:`_ca_matrices`).

    Returns
    -------
    velocity, acceleration : numpy.ndarray of float64
        One per sample, for t_{k+1}.
    loglik : float
        The innovations' log-likelihood (−inf if an innovation variance came out ≤ 0 or NaN).
    scale : float
        The mean of e²/S over the updates: the factor on Q and R (together) that maximises the
        likelihood at this ratio q/R (NaN without an update).
    """
    F, H, shape = _ca_matrices(h)
    kf = kf_class(dim_x=3, dim_z=1)
    kf.F, kf.H = F, H
    kf.Q = q * (shape if q_shape is None else q_shape)
    kf.R = np.array([[r]])
    x0, P0 = _start(y, r, h)
    kf.x, kf.P = x0.reshape(3, 1), P0
    n = y.shape[0]
    out = np.empty((n, 3))
    ll, nis, m = 0.0, 0.0, 0
    for k in range(n):
        z = float(y[k])
        if math.isfinite(z):
            kf.update(z)
            S, e = float(np.asarray(kf.S).reshape(-1)[0]), float(np.asarray(kf.y).reshape(-1)[0])
            # (S ≤ 0: the covariance lost its definiteness to rounding; that q is the worst.)
            ll = ll - 0.5 * (math.log(2.0 * math.pi * S) + e * e / S) if S > 0 else -math.inf
            nis, m = nis + (e * e / S if S > 0 else math.inf), m + 1
        kf.predict()
        out[k] = np.asarray(kf.x).reshape(-1)
    return np.ascontiguousarray(out[:, 1]), np.ascontiguousarray(out[:, 2]), ll, nis / m if m else math.nan


def concentrated(loglik: float, scale: float, updates: int) -> float:
    """The log-likelihood at the best scale of Q and R for their ratio: Q and R (and so every innovation
    variance S) multiplied by ``scale`` = mean e²/S adds m/2 (scale − ln scale − 1).

    Parameters
    ----------
    loglik, scale : float
        :func:`filterpy_run`'s log-likelihood and scale.
    updates : int
        Its number of updates m (the finite samples).

    Returns
    -------
    float
        The concentrated log-likelihood (−inf where the scale is not a positive number).
    """
    if not (scale > 0 and math.isfinite(scale) and math.isfinite(loglik)):
        return -math.inf
    return loglik + 0.5 * updates * (scale - math.log(scale) - 1.0)


def filterpy_likelihood_s(kf_class: Any, y: FloatArray, h: float, r: float,
                          q_shape: Optional[FloatArray] = None) -> Tuple[float, float]:
    """s = log10(q h⁴/R) that maximises the innovations' likelihood, R at its best for each s.

    The search runs over the ratio alone: for each s the filter runs with the nominal R = ``r`` and the
    likelihood is concentrated over a common factor on Q and R (:func:`concentrated`), so that R comes
    from the likelihood as well (a fixed R from a noise estimate made it track the noise where the
    estimate was low: switching noise, the bench's quantised sensor).

    Parameters
    ----------
    kf_class : type
        As for :func:`filterpy_run`.
    y : numpy.ndarray of float64
        The samples.
    h, r : float
        Sampling period [s], measurement noise variance.
    q_shape : numpy.ndarray, optional
        As for :func:`filterpy_run`.

    Returns
    -------
    s : float
        By :func:`likelihood_search` of the negated concentrated log-likelihood.
    r : float
        The measurement noise variance at s: ``r`` times the best scale (Q = q(s, that R)).
    """
    updates = int(np.count_nonzero(np.isfinite(y)))

    def nll(s: float) -> float:
        _, _, ll, scale = filterpy_run(kf_class, y, h, _q_of(s, r, h), r, q_shape)
        return -concentrated(ll, scale, updates)

    s = likelihood_search(nll)
    scale = filterpy_run(kf_class, y, h, _q_of(s, r, h), r, q_shape)[3]
    return s, r * scale if scale > 0 and math.isfinite(scale) else r


def imm_run(kf_class: Any, imm_class: Any, y: FloatArray, h: float, centre_q: float, r: float,
            spread: float = IMM_SPREAD, stay: float = IMM_STAY) -> Tuple[FloatArray, FloatArray]:
    """filterpy's ``IMMEstimator`` over three constant-acceleration filters of process noise centre_q ·
    10^(−spread, 0, +spread), equal initial probabilities, staying probability ``stay`` (the rest split
    evenly); ``update(z)`` (skipped for NaN), ``predict()``: the mixed prior is the estimate for t_{k+1}.

    Parameters
    ----------
    kf_class, imm_class : type
        ``filterpy.kalman.KalmanFilter`` and ``IMMEstimator`` (or stand-ins).
    y : numpy.ndarray of float64
        The samples.
    h, centre_q, r : float
        Sampling period [s], the middle model's q, measurement noise variance.
    spread, stay : float, optional
        Decades between the models; probability of staying in a model.

    Returns
    -------
    velocity, acceleration : numpy.ndarray of float64
        One per sample, for t_{k+1}.
    """
    F, H, shape = _ca_matrices(h)
    x0, P0 = _start(y, r, h)
    filters = []
    for e in (-spread, 0.0, spread):
        kf = kf_class(dim_x=3, dim_z=1)
        kf.F, kf.H, kf.Q, kf.R = F, H, centre_q * 10.0 ** e * shape, np.array([[r]])
        kf.x, kf.P = x0.reshape(3, 1).copy(), P0.copy()
        filters.append(kf)
    M = np.full((3, 3), 0.5 * (1.0 - stay))
    np.fill_diagonal(M, stay)
    imm = imm_class(filters, np.full(3, 1.0 / 3.0), M)
    n = y.shape[0]
    out = np.empty((n, 3))
    for k in range(n):
        z = float(y[k])
        if math.isfinite(z):
            imm.update(z)
        imm.predict()
        out[k] = np.asarray(imm.x).reshape(-1)
    return np.ascontiguousarray(out[:, 1]), np.ascontiguousarray(out[:, 2])


def _filterpy(versions: Dict[str, str], failed: Dict[str, str], notes: List[str]) -> List[Adapter]:
    got = _package("filterpy", _import_filterpy, versions, failed)
    if got is None:
        return []
    KF, IMM = got[0].kalman.KalmanFilter, got[0].kalman.IMMEstimator
    Q_discrete_white_noise, lib = got[0].common.Q_discrete_white_noise, got[1]
    space = _fixed(ParamSpec("s", LIKELIHOOD_LOW, LIKELIHOOD_HIGH))
    model = ("constant-acceleration KalmanFilter (Q = q·Q_discrete_white_noise(3, h, 1), R = σ̂² from the "
             "record's third differences unless the likelihood chooses it, x0 = first sample at rest, P0 "
             "uninformative), update then predict, the prior x̂_{k+1|k}; causal; a NaN sample: predict only")

    def shape(h: float) -> FloatArray:
        return np.asarray(Q_discrete_white_noise(dim=3, dt=h, var=1.0), dtype=np.float64)

    def kf_oracle(y: FloatArray, h: float, p: Dict[str, float]) -> Tuple[FloatArray, FloatArray]:
        r = noise_std(y) ** 2
        v, a, _, _ = filterpy_run(KF, y, h, _q_of(float(p["s"]), r, h), r, shape(h))
        return v, a

    def kf_likelihood(y: FloatArray, h: float, p: Dict[str, float]) -> Tuple[FloatArray, FloatArray]:
        r = noise_std(y) ** 2
        s, r = filterpy_likelihood_s(KF, y, h, r, shape(h))
        v, a, _, _ = filterpy_run(KF, y, h, _q_of(s, r, h), r, shape(h))
        return v, a

    def imm_likelihood(y: FloatArray, h: float, p: Dict[str, float]) -> Tuple[FloatArray, FloatArray]:
        r = noise_std(y) ** 2
        s, r = filterpy_likelihood_s(KF, y, h, r, shape(h))
        return imm_run(KF, IMM, y, h, _q_of(s, r, h), r)

    def imm_oracle(y: FloatArray, h: float, p: Dict[str, float]) -> Tuple[FloatArray, FloatArray]:
        r = noise_std(y) ** 2
        return imm_run(KF, IMM, y, h, _q_of(float(p["s"]), r, h), r)

    search = (f"q/R chosen per record by the innovations' log-likelihood (kf.log_likelihood summed), R at its "
              f"maximum-likelihood value for each ratio (the likelihood concentrated over a common factor on Q "
              f"and R): a grid of s = log10(q h⁴/R) from {LIKELIHOOD_LOW:g} to {LIKELIHOOD_HIGH:g} by "
              f"{LIKELIHOOD_STEP:g}, then SciPy's bounded Brent search within a step of its best")
    imm = (f"IMMEstimator over three such filters of q·10^(−{IMM_SPREAD:g}, 0, +{IMM_SPREAD:g}), staying probability "
           f"{IMM_STAY:g}, equal initial probabilities, the mixed prior x̂_{{k+1|k}}; causal; a NaN sample: predict only")
    return [
        Adapter("filterpy-kalman-likelihood", "filterpy", True, lib,
                f"{model}; {search} (not tuned by the lab)", _fixed(), _const(), kf_likelihood),
        Adapter("filterpy-kalman", "filterpy", True, lib, f"{model}; s = log10(q h⁴/R) tuned by the lab",
                space, _const(s=-8.0), kf_oracle),
        Adapter("filterpy-imm-likelihood", "filterpy", True, lib,
                f"{imm}; the middle q and R chosen as filterpy-kalman-likelihood's (not tuned by the lab)",
                _fixed(), _const(), imm_likelihood),
        Adapter("filterpy-imm", "filterpy", True, lib, f"{imm}; the middle s = log10(q h⁴/R) tuned by the lab",
                space, _const(s=-8.0), imm_oracle),
    ]


def pykalman_run(kf_class: Any, y: FloatArray, h: float, q: Optional[float], r: float,
                 em_iterations: int = 0) -> Tuple[FloatArray, FloatArray]:
    """pykalman's ``KalmanFilter`` (class ``kf_class``), constant acceleration: ``em()`` on the transition and
    observation covariances (``em_iterations`` > 0, from Q = q·(white-noise shape), R = r) or those
    covariances as given, then ``filter()`` (forward only); the predictions x̂_{k+1|k} = F x̂_{k|k}.

    Parameters
    ----------
    kf_class : type
        ``pykalman.KalmanFilter`` (or a stand-in).
    y : numpy.ndarray of float64
        The samples (NaN: masked, no update).
    h, q, r : float
        Sampling period [s], process noise variance (the start of EM), measurement noise variance.
    em_iterations : int, optional
        EM iterations (0: none).

    Returns
    -------
    velocity, acceleration : numpy.ndarray of float64
        One per sample, the predictions F x̂_{k|k} for t_{k+1}.
    """
    x0, P0 = _start(y, r, h)
    F, H, shape = _ca_matrices(h)
    kf = kf_class(transition_matrices=F, observation_matrices=H, transition_covariance=(q or 0.0) * shape,
                  observation_covariance=np.array([[r]]), initial_state_mean=x0, initial_state_covariance=P0)
    ma: Any = np.ma                                   # (untyped in NumPy's stubs)
    z = ma.masked_invalid(y.reshape(-1, 1))
    if em_iterations > 0:
        kf = kf.em(z, n_iter=em_iterations, em_vars=["transition_covariance", "observation_covariance"])
    means, _ = kf.filter(z)
    pred = np.asarray(means) @ F.T
    return np.ascontiguousarray(pred[:, 1]), np.ascontiguousarray(pred[:, 2])


def _pykalman(versions: Dict[str, str], failed: Dict[str, str], notes: List[str]) -> List[Adapter]:
    """pykalman's filter: EM-fitted, and lab-tuned."""
    got = _package("pykalman", _import_pykalman, versions, failed)
    if got is None:
        return []
    KF, lib = got[0].KalmanFilter, got[1]

    def em(y: FloatArray, h: float, p: Dict[str, float]) -> Tuple[FloatArray, FloatArray]:
        r = noise_std(y) ** 2
        return pykalman_run(KF, y, h, _q_of(0.0, r, h), r, EM_ITERATIONS)

    def oracle(y: FloatArray, h: float, p: Dict[str, float]) -> Tuple[FloatArray, FloatArray]:
        r = noise_std(y) ** 2
        return pykalman_run(KF, y, h, _q_of(float(p["s"]), r, h), r)

    model = ("constant-acceleration KalmanFilter, filter() (forward only), the prediction F x̂_{k|k}; causal; NaN "
             "samples masked (no update)")
    return [
        Adapter("pykalman-em", "pykalman", True, lib,
                f"{model}; transition and observation covariances fitted per record by em() ({EM_ITERATIONS} "
                f"iterations, as pykalman's documentation) from Q = (R/h⁴)·(white-noise shape), R = σ̂² "
                f"(not tuned by the lab)", _fixed(), _const(), em),
        Adapter("pykalman-kalman", "pykalman", True, lib,
                f"{model}; Q = q·(white-noise shape), R = σ̂², s = log10(q h⁴/R) tuned by the lab",
                _fixed(ParamSpec("s", LIKELIHOOD_LOW, LIKELIHOOD_HIGH)), _const(s=-8.0), oracle),
    ]


def _alpha_cutoff(alpha: float, h: float) -> float:
    """The 1€ filter's cut-off [Hz] for the smoothing factor α at sampling period h (α = 1/(1 + τ/h), τ = 1/2πf)."""
    return alpha / ((1.0 - alpha) * 2.0 * math.pi * h)


def one_euro_auto(x: FloatArray, h: float) -> Tuple[float, float]:
    """(mincutoff, β) by the 1€ filter's authors' procedure, made automatic on the record.

    The authors (Casiez, Roussel & Vogel, CHI 2012) set β = 0 and lower mincutoff until the jitter at
    rest or at slow speed is gone while the lag stays acceptable, then raise β until the lag of fast
    moves is acceptable. Here, with σ̂ the record's noise (:func:`noise_std`) and the speeds
    |x_{k+w} − x_{k−w}|/(2wh), w = max(1, n/100):

    1. a low pass of factor α leaves a jitter σ_j = σ̂ √(α/(2 − α)) and a lag of (1 − α)/α samples, a
       position error v h (1 − α)/α at speed v. mincutoff is the cut-off at which the two are equal at
       the slow speed v_s, the 10th percentile of the speeds above three times the noise's own
       (σ̂/(√2 w h)); that noise level when none is above it;
    2. β makes the cut-off at the fast speed v_f (the 95th percentile of the speeds) the one whose lag
       error at v_f is that same σ_j: β = (f_c(v_f) − mincutoff)/v_f, at least 0.

    Cut-offs are capped at the Nyquist frequency 1/(2h).

    Parameters
    ----------
    x : numpy.ndarray of float64
        The record (NaN skipped).
    h : float
        Sampling period [s].

    Returns
    -------
    mincutoff : float
        [Hz].
    beta : float
        [Hz per unit of x per second].
    """
    x = x[np.isfinite(x)]
    sigma = noise_std(x)
    nyquist = 0.5 / h
    if x.size < 8:
        return nyquist, 0.0
    w = max(1, x.size // 100)
    speed = np.abs(x[2 * w:] - x[:-2 * w]) / (2 * w * h)
    floor = 3.0 * sigma / (math.sqrt(2.0) * w * h)
    moving = speed[speed > floor]
    v_slow = float(np.percentile(moving, 10)) if moving.size else floor
    v_fast = max(float(np.percentile(speed, 95)), v_slow)

    def excess(log_alpha: float) -> float:          # jitter − lag error at v_slow: rises with α
        a = math.exp(log_alpha)
        return sigma * math.sqrt(a / (2.0 - a)) - v_slow * h * (1.0 - a) / a

    lo, hi = math.log(1e-9), math.log(1.0 - 1e-12)
    if excess(hi) <= 0.0:
        alpha = 1.0 - 1e-12
    elif excess(lo) >= 0.0:
        alpha = 1e-9
    else:
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if excess(mid) < 0.0 else (lo, mid)
        alpha = math.exp(0.5 * (lo + hi))
    mincutoff = min(_alpha_cutoff(alpha, h), nyquist)
    jitter = sigma * math.sqrt(alpha / (2.0 - alpha))
    alpha_fast = 1.0 / (1.0 + jitter / (v_fast * h)) if v_fast > 0 else alpha
    fast = min(_alpha_cutoff(min(alpha_fast, 1.0 - 1e-12), h), nyquist)
    beta = max(0.0, (fast - mincutoff) / v_fast) if v_fast > 0 else 0.0
    return mincutoff, beta


def one_euro_pass(filter_class: Any, x: FloatArray, h: float, mincutoff: float, beta: float,
                  dcutoff: float) -> FloatArray:
    """The derivative of the 1€-filtered record: a ``filter_class(freq=1/h, mincutoff, beta, dcutoff)``
    called on each sample (no timestamps: the rate stays 1/h), then backward differences of its output
    (0 at the first sample). A NaN sample is not given to the filter: the output holds.

    Parameters
    ----------
    filter_class : type
        ``OneEuroFilter.OneEuroFilter`` (or a stand-in).
    x : numpy.ndarray of float64
        The record.
    h, mincutoff, beta, dcutoff : float
        Sampling period [s] and the filter's parameters.

    Returns
    -------
    numpy.ndarray of float64
        The derivative after each sample.
    """
    f = filter_class(freq=1.0 / h, mincutoff=mincutoff, beta=beta, dcutoff=dcutoff)
    n = x.shape[0]
    out = np.empty(n)
    last: Optional[float] = None
    for k in range(n):
        z = float(x[k])
        if math.isfinite(z):
            last = float(f(z))
        out[k] = last if last is not None else 0.0
    d = np.zeros(n)
    d[1:] = np.diff(out) / h
    first = int(np.argmax(np.isfinite(x))) if np.isfinite(x).any() else n
    d[:first + 1] = 0.0                                   # nothing filtered yet, or the first output
    return d


def _one_euro(versions: Dict[str, str], failed: Dict[str, str], notes: List[str]) -> List[Adapter]:
    """The 1€ filter: its defaults, its authors' procedure, and lab-tuned."""
    got = _package("OneEuroFilter", _import_oneeuro, versions, failed)
    if got is None:
        return []
    cls, lib = got[0].OneEuroFilter, got[1]
    dc = ONE_EURO_DEFAULTS["dcutoff"]

    def run(y: FloatArray, h: float, first: Tuple[float, float], second: Optional[Tuple[float, float]]
            ) -> Tuple[FloatArray, FloatArray]:
        v = one_euro_pass(cls, y, h, first[0], first[1], dc)
        mc2, b2 = second if second is not None else one_euro_auto(v, h)
        return v, one_euro_pass(cls, v, h, mc2, b2, dc)

    def default(y: FloatArray, h: float, p: Dict[str, float]) -> Tuple[FloatArray, FloatArray]:
        pair = (ONE_EURO_DEFAULTS["mincutoff"], ONE_EURO_DEFAULTS["beta"])
        return run(y, h, pair, pair)

    def auto(y: FloatArray, h: float, p: Dict[str, float]) -> Tuple[FloatArray, FloatArray]:
        return run(y, h, one_euro_auto(y, h), None)

    def oracle(y: FloatArray, h: float, p: Dict[str, float]) -> Tuple[FloatArray, FloatArray]:
        return run(y, h, (float(p["mincutoff"]), float(p["beta"])), (float(p["mincutoff2"]), float(p["beta2"])))

    def space(h: float) -> Tuple[ParamSpec, ...]:
        top = 0.5 / h
        return (ParamSpec("mincutoff", 1e-4 * top, top, log=True), ParamSpec("beta", 1e-3, 1e7, log=True),
                ParamSpec("mincutoff2", 1e-4 * top, top, log=True), ParamSpec("beta2", 1e-3, 1e7, log=True))

    base = ("1€ filter (OneEuroFilter, freq = 1/h, dcutoff 1 Hz) on the samples, velocity = backward difference "
            "of its output; the acceleration: a second 1€ filter on that velocity, differenced the same way; causal "
            "(it refers to t_{k−1/2}, compared at t_{k+1} like every causal method); a NaN sample: the output holds")
    return [
        Adapter("oneeuro-default", "oneeuro", True, lib,
                f"{base}; the package's defaults (mincutoff 1 Hz, β = 0) for both filters (not tuned)",
                _fixed(), _const(), default),
        Adapter("oneeuro-auto", "oneeuro", True, lib,
                f"{base}; mincutoff and β per record by the authors' procedure made automatic (mincutoff: the "
                f"jitter of the noise σ̂ equal to the lag error at the slow speed; β: the lag error at the fast "
                f"speed equal to that jitter; sidiff_lab.peer_worker.one_euro_auto), the second filter the same "
                f"on the velocity (not tuned by the lab)", _fixed(), _const(), auto),
        Adapter("oneeuro", "oneeuro", True, lib,
                f"{base}; mincutoff, β and the second filter's mincutoff2, β2 tuned by the lab (β ≥ 1e-3, "
                f"which for these signals is β = 0)", space,
                lambda h: {"mincutoff": 1.0, "beta": 1e-3, "mincutoff2": 1.0, "beta2": 1e-3}, oracle),
    ]


def load_adapters() -> Tuple[List[Adapter], Dict[str, str], Dict[str, str], List[str]]:
    """Import the peer packages and build their adapters (the selftest first, always there).

    Returns
    -------
    adapters : list of Adapter
        The available methods.
    versions : dict of str to str
        Version of each imported peer package.
    failed : dict of str to str
        Each peer package that did not import, with the reason.
    notes : list of str
        Methods left out, one line each.
    """
    versions: Dict[str, str] = {}
    failed: Dict[str, str] = {}
    notes: List[str] = []
    adapters = [_selftest()]
    adapters += _pynumdiff(versions, failed, notes)
    adapters += _derivative(versions, failed, notes)
    adapters += _filterpy(versions, failed, notes)
    adapters += _pykalman(versions, failed, notes)
    adapters += _one_euro(versions, failed, notes)
    return adapters, versions, failed, notes


# ---------------------------------------------------------------------------
# Serving
# ---------------------------------------------------------------------------

def _line(exc: BaseException) -> str:
    raw = str(exc.args[0]) if isinstance(exc, KeyError) and exc.args else str(exc)   # KeyError's str() is a repr
    text = " ".join(raw.split())
    return text[:500] if text else type(exc).__name__


def _versions_of(*names: str) -> Dict[str, str]:
    import importlib.metadata as md
    out: Dict[str, str] = {}
    for n in names:
        try:
            out[n] = md.version(n)
        except md.PackageNotFoundError:
            pass
    return out


class _Server:
    def __init__(self) -> None:
        self._adapters: Optional[Dict[str, Adapter]] = None
        self._hello: Dict[str, Any] = {}

    def _load(self) -> Dict[str, Adapter]:
        if self._adapters is None:
            adapters, versions, failed, notes = load_adapters()
            self._adapters = {a.name: a for a in adapters}
            self._hello = {"versions": versions, "failed": failed, "notes": notes,
                           "dependencies": _versions_of("scipy", "scikit-learn", "PyWavelets")}
        return self._adapters

    def _get(self, name: Any) -> Adapter:
        adapters = self._load()
        if not isinstance(name, str) or name not in adapters:
            raise KeyError(f"no peer method {name!r}; available: {', '.join(adapters)}")
        return adapters[name]

    def handle(self, msg: Dict[str, Any], arrays: List[FloatArray]) -> Tuple[Dict[str, Any], List[FloatArray]]:
        op = msg.get("op")
        if op == "hello":
            h = float(msg.get("h", 0.2))
            adapters = self._load()
            reply = {"ok": True, "protocol": PROTOCOL, "pid": os.getpid(), "python": platform.python_version(),
                     "executable": sys.executable, "numpy": np.__version__,
                     "methods": [a.info(h) for a in adapters.values()]}
            reply.update(self._hello)
            return reply, []
        if op == "describe":
            out = {"ok": True}
            out.update(self._get(msg.get("name")).describe(float(msg["h"])))
            return out, []
        if op == "run":
            adapter = self._get(msg.get("name"))
            if len(arrays) != 1:
                raise ValueError(f"run takes one array (y), got {len(arrays)}")
            params = msg.get("params") or {}
            if not isinstance(params, dict):
                raise TypeError("params must be a JSON object")
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                t0, c0 = time.perf_counter(), time.process_time()
                v, a = adapter.run(arrays[0], float(msg["h"]), {str(k): float(x) for k, x in params.items()})
                seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
            return {"ok": True, "seconds": seconds, "cpu_seconds": cpu}, [v, a]
        if op == "sleep":
            time.sleep(float(msg.get("seconds", 0.0)))
            return {"ok": True}, []
        raise ValueError(f"unknown request {op!r}")


def serve(inp: IO[bytes], out: IO[bytes]) -> int:
    """Serve requests from ``inp`` until ``quit`` or the end of the input.

    Parameters
    ----------
    inp : binary file
        Requests.
    out : binary file
        Replies.

    Returns
    -------
    int
        Exit status: 0 after ``quit`` or at the end of the input, 2 after a
        malformed message.
    """
    server = _Server()
    while True:
        try:
            msg, arrays = read_message(inp)
        except EOFError:
            return 0
        except ProtocolError as exc:
            print(f"peer_worker: {exc}", file=sys.stderr)
            return 2
        if msg.get("op") == "quit":
            _reply(out, {"ok": True}, [])
            return 0
        try:
            reply, result = server.handle(msg, arrays)
        except Exception as exc:
            reply, result = {"ok": False, "error": {"type": type(exc).__name__, "message": _line(exc)}}, []
        if not _reply(out, reply, result):
            return 0


def _reply(out: IO[bytes], header: Dict[str, Any], arrays: List[FloatArray]) -> bool:
    try:
        write_message(out, header, arrays)
    except (BrokenPipeError, ValueError):   # the lab went away (ValueError: closed file)
        return False
    return True


def main() -> int:
    """Run the worker on this process's stdin and stdout.

    The protocol gets private copies of file descriptors 0 and 1; fd 0 then
    reads /dev/null and fd 1 writes to stderr, so that nothing a library
    prints can corrupt the replies. SIGINT is ignored: a Ctrl-C in the lab's
    terminal reaches the lab, which closes the pipe (end of input: exit).

    Returns
    -------
    int
        Exit status (see :func:`serve`).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    inp = os.fdopen(os.dup(0), "rb")
    out = os.fdopen(os.dup(1), "wb")
    devnull = os.open(os.devnull, os.O_RDONLY)
    os.dup2(devnull, 0)
    os.close(devnull)
    sys.stdout.flush()
    os.dup2(2, 1)
    try:
        return serve(inp, out)
    finally:
        for f in (inp, out):
            try:
                f.close()
            except OSError:
                pass


if __name__ == "__main__":
    sys.exit(main())
