# SPDX-License-Identifier: MIT
"""The peer libraries (pynumdiff, derivative) behind a pipe, in their own interpreter.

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
    ``derivative`` or ``selftest``), ``causal``, ``library``, ``note``, and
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
- The causal forward Kalman filter gives its one-step prediction
  x̂_{k+1|k}.
- NaN samples (dropouts): the causal Kalman filter skips the measurement
  update (predicts only); pynumdiff's Kalman smoother and spline, which
  handle missing data themselves, get them as they are; every other method
  gets them filled by linear interpolation over the sample index (leading and
  trailing ones: the nearest sample) before the call (:func:`fill_nan`).
"""

from __future__ import annotations

import json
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
           "to_next", "fill_nan", "load_adapters", "serve", "main"]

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
        Name of the method in the lab's tables; ``pynumdiff``, ``derivative`` or ``selftest``.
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
    version = str(getattr(module, "__version__", "?"))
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
