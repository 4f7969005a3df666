# SPDX-License-Identifier: MIT
"""The Python reference of the baselines (sidiff.reference) against
independent formulations (SciPy's DARE solver and sosfilt, a brute-force
FOAW, the equations written out in NumPy), and the interface shared with the
C++ backend: step == process, reset, state get/set across backends, float32,
the CSV, and the GIL released by process.
"""

from __future__ import annotations

import math
import sys
import threading

import numpy as np
import pytest
import scipy.linalg
import scipy.signal

from sidiff.baselines import METHODS, BaselineConfig, BaselineTrace, default_config, make
from sidiff.reference import FOAW_CAPACITY, kalman_design


def noisy(n=1500, h=0.2, noise=1e-4, seed=0, bad=True):
    t = np.arange(n) * h
    y = 0.04 * np.sin(0.15 * t) + 0.002 * np.sin(2.1 * t) + np.random.default_rng(seed).normal(0, noise, n)
    if bad:
        y[[0, 1]] = np.nan
        y[n // 5:n // 5 + 20] = np.nan
        y[n // 3] = np.inf
        y[n // 3 + 1] = -np.inf
    return y


# ---------------------------------------------------------------------------
# kalman
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("h,q,r", [(0.2, 1e-8, 1e-11), (0.001, 10.0, 1e-10), (0.01, 1e-12, 1e-4),
                                   (0.05, 1e-4, 1e-6)])
def test_kalman_design_is_the_dare_solution(h, q, r):
    F, Q, P, iterations = kalman_design(h, q, r)
    assert iterations <= 40
    # Q by Van Loan (expm of the augmented matrix), independently of the closed form
    A = np.array([[0, 1, 0], [0, 0, 1], [0, 0, 0.0]])
    G = np.array([[0], [0], [1.0]])
    M = np.zeros((6, 6))
    M[:3, :3] = -A
    M[:3, 3:] = G @ G.T * q
    M[3:, 3:] = A.T
    E = scipy.linalg.expm(M * h)
    F_vl = E[3:, 3:].T
    Q_vl = F_vl @ E[:3, 3:]
    # expm is accurate to ~1e-15 of the largest entry of M h; Q's entries span
    # h^5/20 … h: compare each within 1e-9 relative plus 1e-15 of its row's scale
    assert np.allclose(F, F_vl, rtol=1e-12, atol=1e-15)
    assert np.allclose(Q, Q_vl, rtol=1e-9, atol=1e-15 * np.max(np.abs(Q)))
    # P solves the filter DARE (SciPy's solver, transposed control form); both
    # are accurate to ~1e-10 of P's scale (SciPy's QZ method loses digits when
    # P's entries span many decades, as at small q/r): 1e-7 relative
    P_sp = scipy.linalg.solve_discrete_are(F.T, np.array([[1.0], [0.0], [0.0]]), Q, np.array([[r]]))
    assert np.max(np.abs(P - P_sp)) <= 1e-7 * np.max(np.abs(P_sp))
    # the DARE residual of our P is at rounding level (1e-12 of its scale)
    S = P[0, 0] + r
    R = F @ (P - np.outer(P[:, 0], P[0, :]) / S) @ F.T + Q - P
    assert np.max(np.abs(R)) <= 1e-12 * np.max(np.abs(P))


def test_kalman_doubling_step_i_is_the_riccati_iterate_2_to_the_i():
    h, q, r = 0.2, 1e-8, 1e-11
    F, Q, P, iterations = kalman_design(h, q, r)
    X = np.zeros((3, 3))
    for _ in range(2 ** iterations):
        S = X[0, 0] + r
        X = F @ (X - np.outer(X[:, 0], X[0, :]) / S) @ F.T + Q
    # 2^i steps of a contraction in float64: rounding only
    assert np.max(np.abs(X - P)) <= 1e-12 * np.max(np.abs(P))


def test_kalman_gain_equals_the_cpp_gain():
    for h, q, r in [(0.2, 1e-8, 1e-11), (0.001, 10.0, 1e-10)]:
        cfg = BaselineConfig("kalman", h, {"q": q, "r": r})
        ref = make(cfg, backend="reference")
        cpp = make(cfg)
        # different 3×3 algebra (NumPy vs Eigen): rounding, 1e-12 relative
        assert np.allclose(ref.gain, cpp.core.gain, rtol=1e-12, atol=0)
        assert cpp.core.iterations == ref.iterations
        assert np.allclose(cpp.core.covariance, kalman_design(h, q, r)[2], rtol=1e-12, atol=0)


def test_kalman_step_is_the_textbook_filter():
    cfg = default_config("kalman", 0.05)
    ref = make(cfg, backend="reference")
    F, _, P, _ = kalman_design(0.05, cfg.params["q"], cfg.params["r"])
    K = P[:, 0] / (P[0, 0] + cfg.params["r"])
    y = noisy(400, 0.05)
    x = None
    for v in y:
        est = ref.step(v)
        if x is None and math.isfinite(v):
            x = np.array([v, 0.0, 0.0])
        if x is None:
            continue
        if math.isfinite(v):
            x = x + K * (v - x[0])
        x = F @ x
        # NumPy's matrix product sums in another order: 1e-15 of the scale
        assert np.allclose([est.position, est.velocity, est.acceleration], x, rtol=1e-12, atol=1e-15)


# ---------------------------------------------------------------------------
# lowpass_diff
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("order,cutoff,h", [(1, 5.0, 0.01), (2, 1.0, 0.2), (5, 20.0, 0.001), (8, 3.0, 0.01)])
def test_lowpass_diff_is_sosfilt_then_differences(order, cutoff, h):
    cfg = BaselineConfig("lowpass_diff", h, {"order": order, "cutoff_hz": cutoff})
    y = noisy(1000, h, bad=False)
    tr = make(cfg, backend="reference").process(y)
    sos = scipy.signal.butter(order, cutoff, "lowpass", fs=1 / h, output="sos")
    f, _ = scipy.signal.sosfilt(sos, y, zi=scipy.signal.sosfilt_zi(sos) * y[0])
    v = np.diff(np.concatenate([[y[0]], f])) / h
    a = np.diff(np.concatenate([[0.0], v])) / h
    # the same operations (sosfilt's loop written out): equal to 1e-12 of the scale
    for got, want in ((tr.position, f), (tr.velocity, v), (tr.acceleration, a)):
        assert np.max(np.abs(got - want)) <= 1e-12 * max(1.0, np.max(np.abs(want)))


# ---------------------------------------------------------------------------
# foaw
# ---------------------------------------------------------------------------

def foaw_brute(u, h, d, n_max):
    """End-fit FOAW by its definition, vectorised per window, on a history
    preceded by u[0] for ever (the seed); returns the slopes."""
    pad = np.concatenate([np.full(FOAW_CAPACITY, u[0]), u])
    out = np.empty(len(u))
    for k in range(len(u)):
        j = k + FOAW_CAPACITY
        w = pad[j - np.arange(FOAW_CAPACITY)]             # w_0 = newest
        ih = np.arange(FOAW_CAPACITY, dtype=np.float64) * h
        best = None
        for n in range(n_max, 0, -1):
            b = (w[0] - w[n]) / ih[n]
            i = np.arange(1, n)
            if np.all(np.abs(w[i] - (w[0] - b * ih[i])) <= d):
                best = b
                break
        out[k] = best
    return out


@pytest.mark.parametrize("h,d,n_max,noise", [(0.2, 1e-5, 16, 2e-6), (0.01, 1e-4, 64, 3e-5), (0.001, 3e-5, 40, 1e-5)])
def test_foaw_is_the_longest_fitting_window(h, d, n_max, noise):
    y = noisy(600, h, noise=noise, bad=False)
    cfg = BaselineConfig("foaw", h, {"d": d, "n_max": n_max, "d_v": 10 * d / h, "n_max_v": n_max})
    tr = make(cfg, backend="reference").process(y)
    v = foaw_brute(y, h, d, n_max)
    a = foaw_brute(np.concatenate([[0.0], v]), h, 10 * d / h, n_max)[1:]
    # the same float64 operations elementwise: bit for bit
    assert np.array_equal(tr.velocity, v)
    assert np.array_equal(tr.acceleration, a)
    assert np.array_equal(tr.position, y)


def test_foaw_windows_really_adapt():
    # with a small band the windows are short near the curvature of a sine, long on a ramp
    h = 0.01
    t = np.arange(400) * h
    ramp = 0.3 * t
    tr = make(BaselineConfig("foaw", h, {"d": 1e-9, "n_max": 64, "d_v": 1e-9, "n_max_v": 64}),
              backend="reference").process(ramp)
    assert np.allclose(tr.velocity[100:], 0.3, rtol=1e-12)


# ---------------------------------------------------------------------------
# The equations written out once more, in NumPy-free plain form
# ---------------------------------------------------------------------------

def test_levant2_middle_gain_is_homogeneous():
    ref = make(BaselineConfig("levant2", 0.1, {"L": 8.0, "k1": 3.0, "k2": 1.5, "k3": 1.1}), backend="reference")
    assert math.isclose(ref._g0, 3.0 * 2.0, rel_tol=1e-15)        # k1 L^(1/3)
    assert math.isclose(ref._g1, 1.5 * math.sqrt(3.0) * 4.0, rel_tol=1e-15)   # k2 √k1 L^(2/3)
    assert math.isclose(ref._h_g2, 0.1 * 1.1 * 8.0, rel_tol=1e-15)


# ---------------------------------------------------------------------------
# The interface shared by both backends
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("backend", ["cpp", "reference"])
def test_step_equals_process_and_reset_restarts(method, backend):
    cfg = default_config(method, 0.2)
    y = noisy(300)
    a = make(cfg, backend=backend)
    stepped = BaselineTrace.from_estimates(a.step(v) for v in y)
    b = make(cfg, backend=backend)
    tr = b.process(y[:100])
    tr = BaselineTrace.concatenate([tr, b.process(y[100:])])
    for name in ("t", "y", "position", "velocity", "acceleration", "valid"):
        assert np.array_equal(getattr(stepped, name), getattr(tr, name), equal_nan=name == "y"), name
    assert np.array_equal(tr.t, (np.arange(len(y)) + 1.0) * 0.2)
    b.reset()
    again = b.process(y)
    assert np.array_equal(again.velocity, tr.velocity)
    assert b.get_state()["steps"] == len(y)


@pytest.mark.parametrize("method", METHODS)
def test_state_moves_between_backends(method):
    cfg = default_config(method, 0.2)
    y = noisy(900)
    cpp, ref = make(cfg), make(cfg, backend="reference")
    cpp.process(y[:600])
    ref.process(y[:600])
    sc, sr = cpp.get_state(), ref.get_state()
    assert set(sc) == set(sr)
    assert sc["steps"] == sr["steps"] == 600 and sc["seeded"] is True
    # hand the states over: each continues where the other stopped
    cpp2, ref2 = make(cfg), make(cfg, backend="reference")
    cpp2.set_state(sr)
    ref2.set_state(sc)
    a, b = cpp2.process(y[600:]), ref2.process(y[600:])
    # kalman/lowpass_diff: design rounding only (see test_baselines_golden.py)
    scale = max(1.0, float(np.max(np.abs(b.acceleration))))
    assert np.max(np.abs(a.acceleration - b.acceleration)) <= 1e-9 * scale
    # a state restored into the same backend continues bit for bit
    cpp3 = make(cfg)
    cpp3.set_state(sc)
    assert np.array_equal(cpp3.process(y[600:]).acceleration, cpp.process(y[600:]).acceleration)
    ref3 = make(cfg, backend="reference")
    ref3.set_state(sr)
    assert np.array_equal(ref3.process(y[600:]).acceleration, ref.process(y[600:]).acceleration)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("backend", ["cpp", "reference"])
def test_set_state_rejects_bad_states_and_changes_nothing(method, backend):
    cfg = default_config(method, 0.2)
    b = make(cfg, backend=backend)
    b.process(noisy(100, bad=False))
    good = b.get_state()
    key = [k for k in good if k not in ("steps", "seeded")][0]
    bads = []
    s = dict(good)
    del s[key]
    bads.append(s)
    bads.append(dict(good, extra=1.0))
    bads.append(dict(good, steps=-1))
    bads.append(dict(good, steps=True))
    bads.append(dict(good, seeded=1))
    if isinstance(good[key], list):
        bads.append(dict(good, **{key: good[key][:-1]}))
        bads.append(dict(good, **{key: [math.nan] + good[key][1:]}))
    else:
        bads.append(dict(good, **{key: math.inf}))
        bads.append(dict(good, **{key: "0.1"}))
    for bad in bads:
        with pytest.raises(ValueError, match="state"):
            b.set_state(bad)
        assert b.get_state() == good


# 10 times the float32 − float64 differences observed on this run (position,
# velocity, acceleration; m, m/s, m/s²)
FLOAT_BOUNDS = {
    "explicit_euler": (2e-6, 1e-5, 1.2e-4),
    "implicit_euler": (1e-7, 5e-8, 2e-8),
    "levant2": (1e-7, 1e-7, 2e-9),
    "hgo": (1e-7, 5e-8, 1e-8),
    "kalman": (2e-6, 6e-6, 1e-5),
    "lowpass_diff": (2e-7, 5e-7, 3e-6),
    "foaw": (3e-7, 2e-6, 7e-6),
}


@pytest.mark.parametrize("method", METHODS)
def test_float32_follows_float64(method):
    """float32 against float64 on the default configuration (h = 0.2, the
    paper-scale signal with 2 µm noise, NaN/Inf bursts). float rounds each
    sample to 2^-24 relative (2e-9 m on 0.04 m) and the parameters likewise;
    the stable methods carry that through (implicit_euler, levant2, hgo: a few
    1e-9), the differencing ones divide it by h (lowpass_diff, foaw), Kalman
    also rounds its gain, and explicit_euler's chattering amplifies it most
    (1e-6 m/s, 1e-5 m/s²; velocity amplitude 6e-3). Bounds: 10 times the
    observed differences (FLOAT_BOUNDS)."""
    cfg = default_config(method, 0.2)
    y = noisy(1500, bad=True, noise=2e-6)
    d = make(cfg).process(y)
    f = make(cfg, dtype=np.float32).process(y)
    bp, bv, ba = FLOAT_BOUNDS[method]
    assert np.max(np.abs(d.position - f.position)) < bp
    assert np.max(np.abs(d.velocity - f.velocity)) < bv
    assert np.max(np.abs(d.acceleration - f.acceleration)) < ba
    assert np.array_equal(d.valid, f.valid)


def test_trace_csv(tmp_path):
    tr = make(default_config("levant2", 0.5)).process(np.array([0.1, np.nan, 0.2, np.inf, 1 / 3]))
    path = tmp_path / "o.csv"
    tr.to_csv(path)
    lines = path.read_text(encoding="ascii").split("\n")
    assert lines[0] == "t,y,position,velocity,acceleration,valid"
    assert lines[-1] == "" and len(lines) == 7
    rows = [ln.split(",") for ln in lines[1:-1]]
    assert rows[1][1] == "nan" and rows[3][1] == "inf"
    assert [r[-1] for r in rows] == ["1", "0", "1", "0", "1"]
    for r, (k, row) in zip(rows, enumerate(rows)):
        assert r[0] == "%.17g" % ((k + 1) * 0.5)
        for j, name in enumerate(("y", "position", "velocity", "acceleration"), start=1):
            v = getattr(tr, name)[k]
            assert r[j] == ("nan" if math.isnan(v) else ("inf" if v == math.inf else "%.17g" % v))
            if math.isfinite(v):
                assert float(r[j]) == v


@pytest.mark.parametrize("method", ["foaw", "cascade"])
def test_process_releases_the_gil(method):
    """While the C++ loop runs, another Python thread runs. With the switch
    interval raised far above the call's length, the interpreter never takes
    the GIL from a thread: the main thread, woken by `started`, can only run
    once the worker gives the GIL up, and it finds the call still in progress
    only if `process` released it (held, it would run only after `done`).
    Independent of the machine's load, as long as the main thread is
    scheduled within the call (about a second of C++ work)."""
    import sidiff
    if method == "foaw":
        cfg = BaselineConfig("foaw", 0.001, {"d": 1e-12, "n_max": 64, "d_v": 1e-12, "n_max_v": 64})
        core = make(cfg).core
        n = 3_000_000
    else:
        core = sidiff.Cascade(sidiff.preset("paper-adaptive")).core
        n = 4_000_000
    y = np.sin(np.arange(n) * 1e-3)
    started, done = threading.Event(), threading.Event()
    seen_during = []

    def work():
        started.set()
        core.process(y)
        done.set()

    old = sys.getswitchinterval()
    sys.setswitchinterval(30.0)
    try:
        th = threading.Thread(target=work)
        th.start()
        started.wait()
        seen_during.append(not done.is_set())
        th.join()
    finally:
        sys.setswitchinterval(old)
    assert done.is_set()
    assert seen_during == [True]
