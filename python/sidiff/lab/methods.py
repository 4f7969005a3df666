"""The methods compared by the lab: one adapter per differentiator.

An adapter (:class:`Method`) has a name, a family (``sidiff``, ``reference``,
``baseline``, ``pynumdiff``, ``derivative``), a ``causal`` flag, a parameter space with
bounds for tuning (:class:`Param`, log or linear, integer or real), default
parameters, and ``make(h, params)``: a runner ``y -> (velocity,
acceleration)``. Construction happens in ``make`` and is not timed; the
runner's call is what ``ns/sample`` measures (for sidiff and the baselines:
the C++ ``process`` call).

Time convention (spec §3): ``velocity[k]``, ``acceleration[k]`` are the
estimates after sample k and are compared with the truth at t_{k+1}.

- Causal methods (sidiff, the baselines, the forward Kalman filter) use
  samples 0 … k only. sidiff's and the baselines' outputs already refer to
  t_{k+1}; the Kalman filter's are its one-step prediction x̂_{k+1|k}.
- Offline methods (most peers: smoothers, splines, centred differences,
  zero-phase filters) see the whole record, future samples included. They
  estimate at the sample times t_k, so the adapter hands on their value at
  t_{k+1} (index k+1) and extrapolates the last one linearly. Tables mark
  them ``causal = no``.
- Peers that return only a first derivative get the acceleration by
  applying the same method to their own velocity estimate; the parameters
  that depend on the signal's scale (spline smoothing, Kalman ratio) are
  tuned separately for that second pass.

``naive-difference`` (backward differences, NumPy) is the floor and always
there. Peer packages (pynumdiff, derivative) and ``sidiff.baselines`` are imported
lazily: :func:`registry` leaves out what is missing and says so in its notes.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from functools import lru_cache
from types import ModuleType
from typing import TYPE_CHECKING, Any, Callable, Dict, FrozenSet, List, Mapping, Tuple

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from ..config import Config

__all__ = ["Param", "Method", "Registry", "registry", "get_method", "PEER_PACKAGES"]

Runner = Callable[[NDArray[np.float64]], Tuple[NDArray[np.float64], NDArray[np.float64]]]
#: Peer packages installed by ``make compare`` into .venv.
PEER_PACKAGES = ("pynumdiff", "derivative")


@dataclass(frozen=True)
class Param:
    """One tuned parameter: bounds, log10 or linear search, integer or real.

    Attributes
    ----------
    name : str
        Name of the parameter (a key of the method's parameters).
    low, high : float
        Bounds.
    log : bool, optional
        Search in log10 (the bounds must then be positive).
    integer : bool, optional
        Round to an integer.
    """

    name: str
    low: float
    high: float
    log: bool = False
    integer: bool = False

    def clip(self, value: float) -> float:
        """``value`` clipped to the bounds (and rounded if integer).

        Parameters
        ----------
        value : float
            A value of the parameter.

        Returns
        -------
        float
            The clipped value.
        """
        v = min(max(float(value), self.low), self.high)
        return float(int(round(v))) if self.integer else v


@dataclass
class Method:
    """An adapter: see the module docstring.

    Attributes
    ----------
    name : str
        Name of the method in the tables.
    family : str
        ``sidiff``, ``reference``, ``baseline``, ``pynumdiff`` or ``derivative``.
    causal : bool
        The estimate after sample k uses samples 0 … k only.
    library : str
        The implementing library and its version.
    space : callable
        ``space(h)``: the tuned parameters for sampling period h (empty: not tuned).
    default : callable
        ``default(h)``: the default parameters for sampling period h.
    factory : callable
        ``factory(h, params)``: builds the runner ``y -> (velocity, acceleration)``.
    note : str, optional
        One line for the report.
    timed : str, optional
        What ``ns/sample`` measures.
    """

    name: str
    family: str
    causal: bool
    library: str
    space: Callable[[float], Tuple[Param, ...]]
    default: Callable[[float], Dict[str, float]]
    factory: Callable[[float, Dict[str, float]], Runner]
    note: str = ""
    timed: str = "Python call"

    def params_space(self, h: float) -> Tuple[Param, ...]:
        """The tuned parameters for sampling period ``h``.

        Parameters
        ----------
        h : float
            Sampling period [s].

        Returns
        -------
        tuple of Param
            The parameter space (empty: not tuned).
        """
        return tuple(self.space(h))

    def defaults(self, h: float) -> Dict[str, float]:
        """The default parameters for sampling period ``h``, clipped to the bounds.

        Parameters
        ----------
        h : float
            Sampling period [s].

        Returns
        -------
        dict of str to float
            Parameter name to value.
        """
        space = {p.name: p for p in self.params_space(h)}
        d = dict(self.default(h))
        return {k: (space[k].clip(v) if k in space else v) for k, v in d.items()}

    @property
    def tunable(self) -> bool:
        """Whether the method has parameters to tune (at h = 0.2 s)."""
        return bool(self.params_space(0.2))

    def make(self, h: float, params: Mapping[str, float]) -> Runner:
        """Build the method for sampling period h (not timed); returns the runner.

        Parameters
        ----------
        h : float
            Sampling period [s].
        params : mapping of str to float
            Parameters; the missing ones take their default.

        Returns
        -------
        callable
            The runner ``y -> (velocity, acceleration)``.
        """
        full = self.defaults(h)
        full.update(params)
        return self.factory(h, full)

    def run(self, y: NDArray[np.float64], h: float,
            params: Mapping[str, float]) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(velocity, acceleration) for the samples y, aligned on t_{k+1}.

        Parameters
        ----------
        y : numpy.ndarray of float64
            The position samples [m].
        h : float
            Sampling period [s].
        params : mapping of str to float
            Parameters; the missing ones take their default.

        Returns
        -------
        tuple of numpy.ndarray of float64
            Velocity and acceleration estimates, one per sample.
        """
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            v, a = self.make(h, params)(np.ascontiguousarray(y, dtype=np.float64))
        return np.asarray(v, dtype=np.float64), np.asarray(a, dtype=np.float64)


@dataclass
class Registry:
    """The available methods, and what was left out.

    Attributes
    ----------
    methods : list of Method
        The methods, in the order of the tables.
    notes : list of str, optional
        One line per package left out.
    versions : dict of str to str, optional
        Version of every optional package used.
    """

    methods: List[Method]
    notes: List[str] = field(default_factory=list)      # one line per package left out
    versions: Dict[str, str] = field(default_factory=dict)

    def names(self) -> List[str]:
        """The names of the methods.

        Returns
        -------
        list of str
            Names, in the order of :attr:`methods`.
        """
        return [m.name for m in self.methods]

    def get(self, name: str) -> Method:
        """The method called ``name`` (``KeyError`` if absent).

        Parameters
        ----------
        name : str
            Name of the method.

        Returns
        -------
        Method
            The method.
        """
        for m in self.methods:
            if m.name == name:
                return m
        raise KeyError(f"method {name!r} is not available; available: {', '.join(self.names())}")


# ---------------------------------------------------------------------------
# sidiff: the cascade of the paper (C++ core)
# ---------------------------------------------------------------------------

def _lambda_params(st: str) -> Tuple[Param, ...]:
    return (Param(f"lambda1_{st}", 0.05, 50.0, log=True), Param(f"lambda2_{st}", 0.01, 50.0, log=True))


def _sidiff_space(adaptive: bool) -> Callable[[float], Tuple[Param, ...]]:
    def space(h: float) -> Tuple[Param, ...]:
        out: Tuple[Param, ...] = ()
        for st in ("a", "b"):
            out += _lambda_params(st)
            if adaptive:
                out += (Param(f"gain_{st}", 0.05, 20.0, log=True), Param(f"epsilon_{st}", 1e-8, 1e-1, log=True),
                        Param(f"tau_{st}", max(h, 1e-3), 20.0, log=True))
            else:
                out += (Param(f"theta_{st}", 0.0, 0.99),)
        return out
    return space


def _sidiff_config(h: float, params: Mapping[str, float], adaptive: bool) -> Config:
    from ..config import preset
    cfg = preset("paper-adaptive" if adaptive else "paper-constant")
    cfg.h = float(h)
    for st in ("a", "b"):
        stage = getattr(cfg.stages, st)
        for key in ("lambda1", "lambda2", "theta"):
            if f"{key}_{st}" in params:
                setattr(stage, key, float(params[f"{key}_{st}"]))
        if adaptive:
            for key in ("gain", "epsilon", "tau"):
                if f"{key}_{st}" in params:
                    setattr(stage.adaptation, key, float(params[f"{key}_{st}"]))
    return cfg.validate()


def _sidiff_default(adaptive: bool) -> Callable[[float], Dict[str, float]]:
    def default(h: float) -> Dict[str, float]:
        from ..config import preset
        cfg = preset("paper-adaptive" if adaptive else "paper-constant")
        out: Dict[str, float] = {}
        for st in ("a", "b"):
            stage = getattr(cfg.stages, st)
            out[f"lambda1_{st}"], out[f"lambda2_{st}"] = stage.lambda1, stage.lambda2
            if adaptive:
                ad = stage.adaptation
                out.update({f"gain_{st}": ad.gain, f"epsilon_{st}": ad.epsilon, f"tau_{st}": max(ad.tau, h)})
            else:
                out[f"theta_{st}"] = stage.theta
        return out
    return default


def _sidiff_factory(adaptive: bool) -> Callable[[float, Dict[str, float]], Runner]:
    def factory(h: float, params: Dict[str, float]) -> Runner:
        from ..cascade import Cascade
        cascade = Cascade(_sidiff_config(h, params, adaptive))

        def run(y: NDArray[np.float64]) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
            tr = cascade.process(y)
            return tr.velocity, tr.acceleration
        return run
    return factory


def _sidiff_methods() -> List[Method]:
    from .. import __version__
    lib = f"sidiff {__version__} (C++)"
    tuned_note = ("λ1, λ2 of both stages and {what} tuned; α = 0.75, 0.7 and the rest as in the paper's "
                  "preset (which is the first member of the initial population)")
    out = [
        Method("sidiff-case1", "sidiff", True, lib, _sidiff_space(False), _sidiff_default(False),
               _sidiff_factory(False), tuned_note.format(what="the constant θ"), "C++ process()"),
        Method("sidiff-case2", "sidiff", True, lib, _sidiff_space(True), _sidiff_default(True),
               _sidiff_factory(True), tuned_note.format(what="the adaptation g, ε, τ"), "C++ process()"),
        Method("sidiff-paper-case1", "sidiff", True, lib, lambda h: (), _sidiff_default(False),
               _sidiff_factory(False), "not tuned: the paper's Case 1 (preset paper-constant, made for h = 0.2 s)",
               "C++ process()"),
        Method("sidiff-paper-case2", "sidiff", True, lib, lambda h: (), _sidiff_default(True),
               _sidiff_factory(True), "not tuned: the paper's Case 2 (preset paper-adaptive, made for h = 0.2 s)",
               "C++ process()"),
    ]
    return out


# ---------------------------------------------------------------------------
# The floor: plain backward differences (always available)
# ---------------------------------------------------------------------------

def _naive_factory(h: float, params: Dict[str, float]) -> Runner:
    def run(y: NDArray[np.float64]) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
        v = np.empty_like(y)
        v[0] = 0.0
        v[1:] = np.diff(y) / h
        a = np.empty_like(y)
        a[0] = 0.0
        a[1:] = np.diff(v) / h
        a[1] = 0.0
        return v, a
    return run


def _naive_method() -> Method:
    return Method("naive-difference", "reference", True, "NumPy", lambda h: (), lambda h: {}, _naive_factory,
                  "not tuned: v_k = (y_k − y_{k−1})/h, a_k = (v_k − v_{k−1})/h, the floor any method must beat; "
                  "refers to t_{k−1/2} and t_{k−1}, so it lags (compared at t_{k+1} like every causal method)",
                  "NumPy call")


# ---------------------------------------------------------------------------
# sidiff.baselines: seven causal baselines (written in parallel; optional)
# ---------------------------------------------------------------------------

_BASELINE_API = ("METHODS", "BaselineConfig", "default_config", "param_space", "make")


def _baseline_methods(notes: List[str], versions: Dict[str, str]) -> List[Method]:
    try:
        from .. import baselines as bl
    except Exception as exc:  # ImportError, or a half-written module
        notes.append(f"sidiff.baselines: not available ({type(exc).__name__}: {exc}); its seven baselines were not run")
        return []
    missing = [name for name in _BASELINE_API if not hasattr(bl, name)]
    if missing:
        notes.append(f"sidiff.baselines: incomplete (no {', '.join(missing)}); its baselines were not run")
        return []
    versions["sidiff.baselines"] = "in-tree"
    integers = frozenset(getattr(bl, "INTEGER_PARAMS", ()))
    return [_baseline_method(bl, name, integers) for name in bl.METHODS]


def _baseline_method(bl: ModuleType, name: str, integers: FrozenSet[str]) -> Method:
    def default(h: float) -> Dict[str, float]:
        return dict(bl.default_config(name, h).params)

    def int_keys(h: float) -> FrozenSet[str]:
        if integers:
            return integers
        return frozenset(k for k, v in default(h).items() if isinstance(v, (int, np.integer)) and not isinstance(v, bool))

    def space(h: float) -> Tuple[Param, ...]:
        ints = int_keys(h)
        return tuple(Param(key, float(lo), float(hi), log=bool(lg), integer=key in ints)
                     for key, (lo, hi, lg) in bl.param_space(name, h).items())

    def factory(h: float, params: Dict[str, float]) -> Runner:
        ints = int_keys(h)
        typed = {k: (int(round(v)) if k in ints else float(v)) for k, v in params.items()}
        obj = bl.make(bl.BaselineConfig(name, h, typed), backend="cpp")

        def run(y: NDArray[np.float64]) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
            tr = obj.process(y)
            return tr.velocity, tr.acceleration
        return run

    return Method(f"baseline-{name}", "baseline", True, "sidiff.baselines (C++)", space, default, factory,
                  "causal baseline of sidiff.baselines; its output after sample k is compared with the truth "
                  "at t_{k+1}", "C++ process()")


# ---------------------------------------------------------------------------
# Peer libraries: pynumdiff and derivative
# ---------------------------------------------------------------------------

def _to_next(d: NDArray[np.float64]) -> NDArray[np.float64]:
    """An offline estimate at t_k, k = 0 … n−1, moved to t_{k+1} (the last one extrapolated linearly)."""
    d = np.asarray(d, dtype=np.float64).reshape(-1)
    out = np.empty_like(d)
    out[:-1] = d[1:]
    out[-1] = 2.0 * d[-1] - d[-2] if d.size > 1 else d[-1]
    return out


def _pass_key(params: Dict[str, float], key: str, which: int) -> float:
    return params[key if which == 1 else f"{key}2"]


def _ca_model(h: float, log_qr: float) -> Tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
                                                NDArray[np.float64], NDArray[np.float64]]:
    """Constant-acceleration model, discretised as pynumdiff.rtsdiff(order=2) does."""
    from scipy.linalg import expm
    order = 2
    q = 10.0 ** int(log_qr / 2)
    r = q / 10.0 ** log_qr
    A_c = np.diag(np.ones(order), 1)
    Q_c = np.zeros(A_c.shape)
    Q_c[-1, -1] = q
    M = np.block([[A_c, Q_c], [np.zeros(A_c.shape), -A_c.T]])
    eM = expm(M * h)
    A_d = eM[:order + 1, :order + 1]
    Q_d = eM[:order + 1, order + 1:] @ A_d.T
    C = np.zeros((1, order + 1))
    C[0, 0] = 1.0
    return A_d, Q_d, C, np.array([[r]]), 100.0 * np.eye(order + 1)


def _pynumdiff_methods(notes: List[str], versions: Dict[str, str]) -> List[Method]:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "install CVXPY" for the methods we do not use
            import pynumdiff
    except Exception as exc:
        notes.append(f"pynumdiff: not installed ({type(exc).__name__}); its methods were not run "
                     "(`make compare` installs it into .venv)")
        return []
    version = getattr(pynumdiff, "__version__", "?")
    versions["pynumdiff"] = version
    lib = f"pynumdiff {version}"
    out: List[Method] = []
    twice_note = "offline; acceleration = the same method applied to its velocity"

    # fn(x, h, params, pass) -> first derivative of x at the sample times; pass 2 differentiates the velocity.
    def bind(fn: Callable[[NDArray[np.float64], float, Dict[str, float], int], Any]
             ) -> Callable[[float, Dict[str, float]], Runner]:
        def factory(h: float, params: Dict[str, float]) -> Runner:
            def run(y: NDArray[np.float64]) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
                v = np.asarray(fn(y, h, params, 1), dtype=np.float64)
                a = np.asarray(fn(v, h, params, 2), dtype=np.float64)
                return _to_next(v), _to_next(a)
            return run
        return factory

    if hasattr(pynumdiff, "finitediff"):
        out.append(Method(
            "pynumdiff-finitediff", "pynumdiff", False, lib,
            lambda h: (Param("num_iterations", 1, 64, log=True, integer=True),),
            lambda h: {"num_iterations": 1},
            bind(lambda x, h, p, w: pynumdiff.finitediff(x, h, num_iterations=int(p["num_iterations"]), order=2)[1]),
            "centred 2nd-order differences, iterated differentiate/integrate smoothing; " + twice_note))
    if hasattr(pynumdiff, "savgoldiff"):
        out.append(Method(
            "pynumdiff-savgoldiff", "pynumdiff", False, lib,
            lambda h: (Param("degree", 1, 5, integer=True), Param("window_size", 5, 401, log=True, integer=True),
                       Param("smoothing_win", 1, 401, log=True, integer=True)),
            lambda h: {"degree": 3, "window_size": 21, "smoothing_win": 21},
            bind(lambda x, h, p, w: pynumdiff.savgoldiff(
                x, h, degree=int(p["degree"]), window_size=_odd(p["window_size"]),
                smoothing_win=int(p["smoothing_win"]))[1]),
            "Savitzky–Golay (scipy) + Gaussian smoothing; " + twice_note))
    if hasattr(pynumdiff, "butterdiff"):
        out.append(Method(
            "pynumdiff-butterdiff", "pynumdiff", False, lib,
            lambda h: (Param("filter_order", 1, 6, integer=True), Param("cutoff_freq", 1e-3, 0.99, log=True)),
            lambda h: {"filter_order": 2, "cutoff_freq": 0.1},
            bind(lambda x, h, p, w: pynumdiff.butterdiff(
                x, h, filter_order=int(p["filter_order"]), cutoff_freq=float(p["cutoff_freq"]))[1]),
            "zero-phase Butterworth (filtfilt) + centred differences; " + twice_note))
    if hasattr(pynumdiff, "splinediff"):
        out.append(Method(
            "pynumdiff-splinediff", "pynumdiff", False, lib,
            lambda h: (Param("s", 1e-16, 1.0, log=True), Param("s2", 1e-12, 1e3, log=True)),
            lambda h: {"s": 1e-6, "s2": 1e-3},
            bind(lambda x, h, p, w: pynumdiff.splinediff(x, h, degree=3, s=float(_pass_key(p, "s", w)))[1]),
            "smoothing cubic spline (scipy splrep); s for the position, s2 for the velocity pass; " + twice_note))
    if hasattr(pynumdiff, "kalman_filter") and hasattr(pynumdiff, "rts_smooth"):
        kspace = lambda h: (Param("log_qr", -4.0, 24.0),)  # noqa: E731
        kdefault = lambda h: {"log_qr": 8.0}  # noqa: E731

        def rts(h: float, params: Dict[str, float]) -> Runner:
            A, Q, C, R, P0 = _ca_model(h, float(params["log_qr"]))

            def run(y: NDArray[np.float64]) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
                x0 = np.array([y[0], 0.0, 0.0])
                pre, post, P_pre, P_post = pynumdiff.kalman_filter(y, x0, P0, A, Q, C, R)
                xs = pynumdiff.rts_smooth(A, pre, post, P_pre, P_post, compute_P_smooth=False)
                return _to_next(xs[:, 1]), _to_next(xs[:, 2])
            return run

        def kf(h: float, params: Dict[str, float]) -> Runner:
            A, Q, C, R, P0 = _ca_model(h, float(params["log_qr"]))

            def run(y: NDArray[np.float64]) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
                x0 = np.array([y[0], 0.0, 0.0])
                post = pynumdiff.kalman_filter(y, x0, P0, A, Q, C, R, save_P=False)
                pred = post @ A.T                     # x̂_{k+1|k}: the estimate for t_{k+1}
                return pred[:, 1], pred[:, 2]
            return run

        out.append(Method(
            "pynumdiff-kalman-rts", "pynumdiff", False, lib, kspace, kdefault, rts,
            "constant-acceleration Kalman + RTS smoother (pynumdiff.kalman_filter, rts_smooth; model as "
            "rtsdiff(order=2)); log_qr = log10(q/r); offline"))
        out.append(Method(
            "pynumdiff-kalman-filter", "pynumdiff", True, lib, kspace, kdefault, kf,
            "constant-acceleration Kalman filter, forward pass only (pynumdiff.kalman_filter), one-step "
            "prediction x̂_{k+1|k}; causal"))
    if hasattr(pynumdiff, "iterative_velocity"):
        out.append(Method(
            "pynumdiff-tv-iterative", "pynumdiff", False, lib,
            lambda h: (Param("gamma", 1e-8, 10.0, log=True), Param("num_iterations", 1, 10, integer=True)),
            lambda h: {"gamma": 1e-3, "num_iterations": 2},
            bind(lambda x, h, p, w: pynumdiff.iterative_velocity(
                x, h, num_iterations=int(p["num_iterations"]), gamma=float(p["gamma"]), cg_maxiter=200,
                scale="large")[1]),
            "total-variation regularised derivative (Chartrand, iterative; no CVXPY); " + twice_note))
    return out


def _odd(v: float) -> int:
    n = int(round(v))
    return n if n % 2 else n + 1


def _derivative_methods(notes: List[str], versions: Dict[str, str]) -> List[Method]:
    try:
        import derivative
    except Exception as exc:
        notes.append(f"derivative: not installed ({type(exc).__name__}); its methods were not run "
                     "(`make compare` installs it into .venv)")
        return []
    version = getattr(derivative, "__version__", "?")
    versions["derivative"] = version
    lib = f"derivative {version}"
    twice_note = "offline; acceleration = the same method applied to its velocity"

    def bind(make_kind: Callable[[Dict[str, float], int], Any]) -> Callable[[float, Dict[str, float]], Runner]:
        def factory(h: float, params: Dict[str, float]) -> Runner:
            first, second = make_kind(params, 1), make_kind(params, 2)

            def run(y: NDArray[np.float64]) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
                t = np.arange(y.shape[0]) * h
                v = np.asarray(first.d(y, t), dtype=np.float64)
                a = np.asarray(second.d(v, t), dtype=np.float64)
                return _to_next(v), _to_next(a)
            return run
        return factory

    out = [
        Method("derivative-finitedifference", "derivative", False, lib,
               lambda h: (Param("k", 1, 50, log=True, integer=True),), lambda h: {"k": 1},
               bind(lambda p, w: derivative.FiniteDifference(k=int(p["k"]))),
               "symmetric finite difference through 2k+1 points; " + twice_note),
        Method("derivative-savitzkygolay", "derivative", False, lib,
               lambda h: (Param("order", 1, 4, integer=True), Param("half_window", 2, 200, log=True, integer=True)),
               lambda h: {"order": 2, "half_window": 10},
               bind(lambda p, w: derivative.SavitzkyGolay(order=int(p["order"]), left=int(p["half_window"]),
                                                         right=int(p["half_window"]), iwindow=True)),
               "local least-squares polynomial on ±half_window samples; " + twice_note),
        Method("derivative-spline", "derivative", False, lib,
               lambda h: (Param("s", 1e-16, 1.0, log=True), Param("s2", 1e-12, 1e3, log=True)),
               lambda h: {"s": 1e-6, "s2": 1e-3},
               bind(lambda p, w: derivative.Spline(s=float(_pass_key(p, "s", w)))),
               "smoothing cubic spline; s for the position, s2 for the velocity pass; " + twice_note),
        Method("derivative-kalman", "derivative", False, lib,
               lambda h: (Param("alpha", 1e-12, 1e6, log=True), Param("alpha2", 1e-12, 1e6, log=True)),
               lambda h: {"alpha": 1e-4, "alpha2": 1e-2},
               bind(lambda p, w: derivative.Kalman(alpha=float(_pass_key(p, "alpha", w)))),
               "Kalman smoother (dense global solve); alpha for the position, alpha2 for the velocity pass; "
               + twice_note),
        Method("derivative-trendfiltered", "derivative", False, lib,
               lambda h: (Param("order", 0, 2, integer=True), Param("alpha", 1e-10, 1e2, log=True)),
               lambda h: {"order": 1, "alpha": 1e-4},
               bind(lambda p, w: derivative.TrendFiltered(order=int(p["order"]), alpha=float(p["alpha"]),
                                                          max_iter=1000)),
               "trend filtering (sklearn Lasso); " + twice_note),
    ]
    return out


# ---------------------------------------------------------------------------

def registry(peers: bool = True, baselines: bool = True) -> Registry:
    """Every available method, and one note per package left out.

    Parameters
    ----------
    peers : bool, optional
        Include the peer packages (pynumdiff, derivative) when installed.
    baselines : bool, optional
        Include the baselines of ``sidiff.baselines``.

    Returns
    -------
    Registry
        The methods, notes and versions.
    """
    notes: List[str] = []
    versions: Dict[str, str] = {}
    methods = _sidiff_methods() + [_naive_method()]
    if baselines:
        methods += _baseline_methods(notes, versions)
    if peers:
        methods += _pynumdiff_methods(notes, versions)
        methods += _derivative_methods(notes, versions)
    else:
        notes.append("peer packages (pynumdiff, derivative): left out (--no-peers)")
    return Registry(methods, notes, versions)


@lru_cache(maxsize=4)
def _cached(peers: bool, baselines: bool) -> Registry:
    return registry(peers, baselines)


def get_method(name: str, peers: bool = True, baselines: bool = True) -> Method:
    """The method called ``name`` (registry built once per process).

    Parameters
    ----------
    name : str
        Name of the method.
    peers : bool, optional
        Include the peer packages in the registry.
    baselines : bool, optional
        Include the baselines of ``sidiff.baselines`` in the registry.

    Returns
    -------
    Method
        The method (``KeyError`` if not available).
    """
    return _cached(peers, baselines).get(name)
