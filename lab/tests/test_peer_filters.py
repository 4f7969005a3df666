# SPDX-License-Identifier: MIT
"""The adapters of the filters users pick (sidiff_lab.peer_worker: filterpy's Kalman filter and IMM,
pykalman's, the 1€ filter), tested without the peers' environment.

Debian's Python has none of those packages, so their logic runs here on stand-ins with the packages'
interfaces: a Kalman filter class with filterpy's attributes (x, P, F, H, Q, R, y, S; update, predict),
an IMM with filterpy's equations, pykalman's ``filter``/``em`` interface and the 1€ filter of its
authors' reference code. Where the package itself is importable the same checks run on it too (the
peers' virtual environment of ``make compare``)."""

import math

import numpy as np
import pytest

from sidiff_lab import peer_worker as pw


class FakeKF:
    """filterpy.kalman.KalmanFilter's interface, its equations (update then predict; Joseph form)."""

    def __init__(self, dim_x, dim_z):
        self.x = np.zeros((dim_x, 1))
        self.P = np.eye(dim_x)
        self.F = np.eye(dim_x)
        self.H = np.zeros((dim_z, dim_x))
        self.Q = np.eye(dim_x)
        self.R = np.eye(dim_z)
        self.y = np.zeros((dim_z, 1))
        self.S = np.eye(dim_z)
        self.likelihood = 1.0

    def update(self, z):
        self.y = np.array([[z]]) - self.H @ self.x
        self.S = self.H @ self.P @ self.H.T + self.R
        K = self.P @ self.H.T @ np.linalg.inv(self.S)
        self.x = self.x + K @ self.y
        I_KH = np.eye(self.x.shape[0]) - K @ self.H
        self.P = I_KH @ self.P @ I_KH.T + K @ self.R @ K.T
        s, e = float(self.S[0, 0]), float(self.y[0, 0])
        self.likelihood = math.exp(-0.5 * e * e / s) / math.sqrt(2 * math.pi * s)

    def predict(self):
        self.x = self.F @ self.x
        self.P = self.F @ self.P @ self.F.T + self.Q


class FakeIMM:
    """filterpy.kalman.IMMEstimator's interface and equations (mixing in predict, model probabilities in update)."""

    def __init__(self, filters, mu, M):
        self.filters, self.mu, self.M = filters, np.asarray(mu, float), np.asarray(M, float)
        self._mix()
        self.x = sum(m * f.x for m, f in zip(self.mu, self.filters))

    def _mix(self):
        self.cbar = self.mu @ self.M
        self.omega = (self.M * self.mu[:, None]) / self.cbar

    def update(self, z):
        for f in self.filters:
            f.update(z)
        self.mu = self.cbar * np.array([f.likelihood for f in self.filters])
        self.mu /= self.mu.sum()
        self._mix()

    def predict(self):
        xs = [sum(self.omega[i, j] * f.x for i, f in enumerate(self.filters)) for j in range(len(self.filters))]
        Ps = []
        for j in range(len(self.filters)):
            P = 0
            for i, f in enumerate(self.filters):
                d = f.x - xs[j]
                P = P + self.omega[i, j] * (d @ d.T + f.P)
            Ps.append(P)
        for f, x, P in zip(self.filters, xs, Ps):
            f.x, f.P = x, P
            f.predict()
        self.x = sum(m * f.x for m, f in zip(self.mu, self.filters))


def _ca_record(n, h, q, r, seed):
    """A record of the constant-acceleration model itself: white acceleration increments of variance q."""
    rng = np.random.default_rng(seed)
    F = pw._ca_matrices(h)[0]
    x = np.zeros(3)
    g = np.array([0.5 * h * h, h, 1.0])
    xs, vs = [], []
    for _ in range(n + 1):
        xs.append(x.copy())
        x = F @ x + g * rng.normal(0.0, math.sqrt(q))
    xs = np.array(xs)
    y = xs[:-1, 0] + rng.normal(0.0, math.sqrt(r), n)
    return y, xs[1:, 1], xs[1:, 2]          # truth at t_{k+1}


def test_noise_std_finds_white_noise_under_a_smooth_signal_and_is_never_zero():
    h, n = 0.01, 4000
    t = np.arange(n) * h
    for sigma in (1e-5, 1e-3):
        y = 0.01 * np.sin(2 * np.pi * 0.2 * t) + sigma * np.random.default_rng(1).standard_normal(n)
        assert pw.noise_std(y) == pytest.approx(sigma, rel=0.08)
    assert pw.noise_std(np.zeros(100)) > 0
    q = 1e-5                                           # quantised standstill then a move: MAD 0, falls back
    y = q * np.round(np.concatenate([np.zeros(500), np.linspace(0, 0.01, 500)]) / q)
    assert 0 < pw.noise_std(y) < q
    y[::7] = np.nan
    assert math.isfinite(pw.noise_std(y))


def test_likelihood_search_finds_the_minimum_between_grid_points_and_keeps_the_grid_best():
    calls = []

    def nll(s):
        calls.append(s)
        return (s - 1.37) ** 2
    assert pw.likelihood_search(nll) == pytest.approx(1.37, abs=0.03)
    assert len(calls) < 40                              # 11 grid points and a short Brent search
    # Two minima: the grid's best basin wins (a user's grid, then a local refinement).
    assert pw.likelihood_search(lambda s: min((s + 9.1) ** 2, (s - 3.2) ** 2 + 0.5)) == pytest.approx(-9.1, abs=0.03)
    assert pw.likelihood_search(lambda s: -s) == pytest.approx(pw.LIKELIHOOD_HIGH, abs=0.03)
    assert pw.likelihood_search(lambda s: math.nan if s > -5 else (s + 7) ** 2) == pytest.approx(-7, abs=0.03)


def test_filterpy_run_predicts_the_next_state_and_its_likelihood_picks_the_true_noises():
    h, q, r = 0.01, 1e-6, 1e-8
    y, v, a = _ca_record(1200, h, q, r, 2)
    s_true = math.log10(q * h ** 4 / r)
    # From a nominal R a hundred times too small, the likelihood recovers the simulating model's ratio q/R
    # and its R (a fixed R that low makes the filter's own likelihood prefer tracking the noise).
    s, r_ml = pw.filterpy_likelihood_s(FakeKF, y, h, r / 100)
    assert abs(s - s_true) < 0.5, (s, s_true)
    assert r_ml == pytest.approx(r, rel=0.1)
    # What the concentration mends: with R fixed that low, the plain likelihood prefers a q that tracks the noise.
    low = [pw.filterpy_run(FakeKF, y, h, pw._q_of(x, r / 100, h), r / 100)[2] for x in (s_true, s_true + 2)]
    assert low[1] > low[0]
    vq, aq, ll, scale = pw.filterpy_run(FakeKF, y, h, pw._q_of(s_true, r, h), r)
    assert scale == pytest.approx(1.0, rel=0.1)          # the true model's innovations are white of variance S
    vb, _, llb, _ = pw.filterpy_run(FakeKF, y, h, pw._q_of(s_true + 3, r, h), r)
    assert ll > llb
    n = int(np.isfinite(y).sum())
    assert pw.concentrated(ll, 1.0, n) == ll and pw.concentrated(ll, 2.0, n) > ll
    assert pw.concentrated(ll, 0.0, n) == -math.inf
    err = np.sqrt(np.mean((vq[100:] - v[100:]) ** 2))
    lagged = np.sqrt(np.mean((vq[100:-1] - v[101:]) ** 2))     # one sample off: the alignment matters
    assert err < np.sqrt(np.mean((vb[100:] - v[100:]) ** 2)) and err < lagged
    # A NaN sample is a prediction only: the output stays finite and the record's length.
    y2 = y.copy()
    y2[500:505] = np.nan
    v2, a2, _, _ = pw.filterpy_run(FakeKF, y2, h, pw._q_of(s_true, r, h), r)
    assert v2.shape == y.shape and np.all(np.isfinite(v2)) and np.all(np.isfinite(a2))
    # (the prior's scale, the finite samples' standard deviation, moves a little with the NaNs)
    np.testing.assert_allclose(v2[:500], vq[:500], rtol=1e-5, atol=0)
    assert np.sqrt(np.mean((v2[510:] - v[510:]) ** 2)) < 1.2 * err


def test_filterpy_run_is_exact_on_a_noise_free_parabola():
    h = 0.02
    t = np.arange(400) * h
    y = 0.3 * t * t - 0.1 * t + 0.05                  # a = 0.6, v(t) = 0.6 t − 0.1
    v, a, _, _ = pw.filterpy_run(FakeKF, y, h, pw._q_of(-12, 1e-12, h), 1e-12)
    np.testing.assert_allclose(v[50:], 0.6 * (t[50:] + h) - 0.1, rtol=0, atol=1e-5)
    np.testing.assert_allclose(a[50:], 0.6, rtol=0, atol=1e-4)


def test_imm_mixes_its_models_and_follows_a_change_of_dynamics():
    h, r = 0.01, 1e-8
    y_slow, v_slow, _ = _ca_record(1000, h, 1e-8, r, 4)
    y_fast, v_fast, _ = _ca_record(1000, h, 1e-4, r, 5)
    y = np.concatenate([y_slow, y_fast - y_fast[0] + y_slow[-1]])
    v = np.concatenate([v_slow, v_fast])
    centre = 1e-6                                        # spread 2: the models 1e-8, 1e-6, 1e-4
    vi, ai = pw.imm_run(FakeKF, FakeIMM, y, h, centre, r, spread=2.0)
    vk = pw.filterpy_run(FakeKF, y, h, centre, r)[0]
    assert vi.shape == y.shape and np.all(np.isfinite(vi)) and np.all(np.isfinite(ai))
    e_imm = np.sqrt(np.mean((vi[100:] - v[100:]) ** 2))
    e_kf = np.sqrt(np.mean((vk[100:] - v[100:]) ** 2))
    assert e_imm < e_kf                                  # the bank beats its own middle model


def test_pykalman_run_masks_nan_and_predicts_one_step():
    seen = {}

    class FakePK:
        def __init__(self, **kw):
            seen.update(kw)
            self.kw = kw

        def em(self, z, n_iter, em_vars):
            seen["em"] = (n_iter, tuple(em_vars))
            return self

        def filter(self, z):
            seen["mask"] = np.ma.getmaskarray(z).ravel().copy()
            kf = FakeKF(3, 1)
            kf.F, kf.H, kf.Q, kf.R = (self.kw["transition_matrices"], self.kw["observation_matrices"],
                                      self.kw["transition_covariance"], self.kw["observation_covariance"])
            kf.x = self.kw["initial_state_mean"].reshape(3, 1)
            kf.P = self.kw["initial_state_covariance"]
            means = []
            for k in range(z.shape[0]):       # pykalman: x̂_{k|k} (predict into k, then update)
                if k:
                    kf.predict()
                if not np.ma.getmaskarray(z)[k, 0]:
                    kf.update(float(z[k, 0]))
                means.append(kf.x.ravel().copy())
            return np.array(means), None

    h, q, r = 0.01, 1e-6, 1e-8
    y, v, _ = _ca_record(800, h, q, r, 6)
    y[100] = np.nan
    vp, ap = pw.pykalman_run(FakePK, y, h, q, r, em_iterations=5)
    assert seen["em"] == (5, ("transition_covariance", "observation_covariance"))
    assert seen["mask"].sum() == 1 and seen["mask"][100]
    vf = pw.filterpy_run(FakeKF, y, h, q, r)[0]        # the same filter through filterpy's loop
    np.testing.assert_allclose(vp, vf, rtol=0, atol=1e-9 * np.max(np.abs(vf)))
    pw.pykalman_run(FakePK, y, h, q, r)
    assert seen["em"] == (5, ("transition_covariance", "observation_covariance"))   # no em() without iterations


class RefOneEuro:
    """The 1€ filter of its authors' reference code (Casiez et al.), without timestamps."""

    def __init__(self, freq, mincutoff=1.0, beta=0.0, dcutoff=1.0):
        self.freq, self.mincutoff, self.beta, self.dcutoff = freq, mincutoff, beta, dcutoff
        self.x_prev = None
        self.dx_prev = 0.0

    def _alpha(self, cutoff):
        tau = 1.0 / (2 * math.pi * cutoff)
        return 1.0 / (1.0 + tau * self.freq)

    def __call__(self, x):
        if self.x_prev is None:
            self.x_prev = x
            return x
        dx = (x - self.x_prev) * self.freq
        a_d = self._alpha(self.dcutoff)
        self.dx_prev = a_d * dx + (1 - a_d) * self.dx_prev
        a = self._alpha(self.mincutoff + self.beta * abs(self.dx_prev))
        self.x_prev = a * x + (1 - a) * self.x_prev
        return self.x_prev


def test_one_euro_pass_differences_the_filtered_output_and_holds_over_nan():
    h = 0.01
    y = np.cumsum(np.random.default_rng(7).standard_normal(300)) * 1e-4
    d = pw.one_euro_pass(RefOneEuro, y, h, 2.0, 10.0, 1.0)
    f = RefOneEuro(1 / h, 2.0, 10.0, 1.0)
    out = np.array([f(float(z)) for z in y])
    np.testing.assert_array_equal(d[1:], np.diff(out) / h)
    assert d[0] == 0.0
    y2 = y.copy()
    y2[50:53] = np.nan
    d2 = pw.one_euro_pass(RefOneEuro, y2, h, 2.0, 10.0, 1.0)
    assert np.all(d2[50:53] == 0.0) and np.all(np.isfinite(d2))     # the output holds: no motion
    np.testing.assert_array_equal(d2[:50], d[:50])


def test_one_euro_auto_balances_jitter_and_lag_and_raises_beta_with_motion():
    h, n = 0.01, 3000
    t = np.arange(n) * h
    rng = np.random.default_rng(8)
    x = 0.01 * np.sin(2 * np.pi * 0.3 * t)
    cutoffs = []
    for sigma in (3e-4, 1e-3):
        y = x + sigma * rng.standard_normal(n)
        mc, beta = pw.one_euro_auto(y, h)
        assert 0 < mc < 0.5 / h and beta > 0
        cutoffs.append(mc)
        a = 1.0 / (1.0 + 1.0 / (2 * math.pi * mc * h))            # the chosen cut-off's factor
        jitter = pw.noise_std(y) * math.sqrt(a / (2 - a))
        w = n // 100
        speed = np.abs(y[2 * w:] - y[:-2 * w]) / (2 * w * h)
        moving = speed[speed > 3 * pw.noise_std(y) / (math.sqrt(2) * w * h)]
        v_slow = np.percentile(moving, 10)
        assert jitter == pytest.approx(v_slow * h * (1 - a) / a, rel=1e-6)   # step 1: the balance
        # Step 2: at the fast speed the cut-off mincutoff + β v_fast lags by that same jitter.
        v_fast = np.percentile(speed, 95)
        fc = mc + beta * v_fast
        assert fc < 0.5 / h                             # (below the cap at Nyquist)
        af = 1.0 / (1.0 + 1.0 / (2 * math.pi * fc * h))
        assert v_fast * h * (1 - af) / af == pytest.approx(jitter, rel=1e-6)
    assert cutoffs[1] < cutoffs[0]                      # more noise: a lower min cut-off
    # Little noise: the balance lies past Nyquist, where the cut-offs stop (no filtering, β = 0).
    assert pw.one_euro_auto(x + 1e-6 * rng.standard_normal(n), h) == (0.5 / h, 0.0)
    # A still, noisy record: the noise's own speed is the slow speed.
    mc, beta = pw.one_euro_auto(1e-4 * rng.standard_normal(n), h)
    assert 0 < mc <= 0.5 / h and beta >= 0


# The packages live in the peers' environment (`make compare` makes it), not in Debian's Python that
# runs the tests: skipped there, run where they are installed.
@pytest.mark.may_skip
def test_the_real_packages_match_the_stand_ins_where_installed():
    filterpy = pytest.importorskip("filterpy.kalman", reason="filterpy is in the peers' environment only")
    from filterpy.common import Q_discrete_white_noise
    h, q, r = 0.01, 1e-6, 1e-8
    np.testing.assert_array_equal(pw._ca_matrices(h)[2], Q_discrete_white_noise(dim=3, dt=h, var=1.0))
    y, _, _ = _ca_record(500, h, q, r, 9)
    real = pw.filterpy_run(filterpy.KalmanFilter, y, h, q, r)
    fake = pw.filterpy_run(FakeKF, y, h, q, r)
    np.testing.assert_allclose(real[0], fake[0], rtol=1e-7, atol=0)
    assert real[2] == pytest.approx(fake[2], rel=1e-9)


# The packages live in the peers' environment (`make compare` makes it), not in Debian's Python that
# runs the tests: skipped there, run where they are installed.
@pytest.mark.may_skip
def test_the_real_imm_and_one_euro_filter_match_the_stand_ins_where_installed():
    kalman = pytest.importorskip("filterpy.kalman", reason="filterpy is in the peers' environment only")
    h, r = 0.01, 1e-8
    y, _, _ = _ca_record(600, h, 1e-8, r, 4)
    real = pw.imm_run(kalman.KalmanFilter, kalman.IMMEstimator, y, h, 1e-6, r, spread=2.0)
    fake = pw.imm_run(FakeKF, FakeIMM, y, h, 1e-6, r, spread=2.0)
    np.testing.assert_allclose(real[0], fake[0], rtol=1e-9, atol=1e-12 * np.max(np.abs(fake[0])))
    one_euro = pytest.importorskip("OneEuroFilter", reason="OneEuroFilter is in the peers' environment only")
    x = np.cumsum(np.random.default_rng(7).standard_normal(300)) * 1e-4
    np.testing.assert_allclose(pw.one_euro_pass(one_euro.OneEuroFilter, x, h, 2.0, 10.0, 1.0),
                               pw.one_euro_pass(RefOneEuro, x, h, 2.0, 10.0, 1.0), rtol=1e-12, atol=1e-15)
