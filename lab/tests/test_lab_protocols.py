# SPDX-License-Identifier: MIT
"""The lab's two protocols and its convergence bookkeeping, on a tiny grid.

- ``oracle`` tunes a method on each scenario; ``once`` tunes it on the
  nominal scenario of its h and scores those parameters, unchanged, on the
  others: checked by re-scoring the once parameters independently.
- The ratio to the best oracle-tuned causal method is 1 for that method
  and at least 1 for every other causal one.
- A deliberately under-budgeted tuning is flagged not converged; one with
  the lab's budget on a two-parameter method is flagged converged.

No test here depends on the machine's speed or load: the tunings run without
a time limit (``max_seconds=math.inf``: driven by evaluation counts alone),
and those of the time limits run on a manual clock (sidiff.tuning.clock) that
each evaluation moves by what it "costs".
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from sidiff.tuning import clock
from sidiff_lab.compare import Settings, compare
from sidiff.tuning.spaces import sidiff_space
from sidiff_lab.methods import registry
from sidiff_lab.report import add_ratios, nominal_against_constant_theta, ranking, target_table
from sidiff_lab.rows import ResultRow
from sidiff_lab.scenarios import ScenarioSpec, generate, nominal
from sidiff.tuning.tuner import Budget, best_at, bounds, converged, decode, encode, score, tune

H = 0.2
N = 300          # samples per run: 60 s at h = 0.2 s, enough for the sines' slowest component to move
METHODS = ("baseline-kalman", "baseline-lowpass_diff", "naive-difference")


def _specs():
    nom = nominal(H, N)
    other = ScenarioSpec("sines", 1e-3, H, nom.duration_s, nom.steady_from_s)
    switching = ScenarioSpec("sines", 1e-3, H, nom.duration_s, nom.steady_from_s, noise="switching")
    return nom, other, switching


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    nom, other, switching = _specs()
    settings = Settings(budget=Budget(per_dim=20, min_evaluations=40, extend=2.0, max_seconds=math.inf),
                        train_seeds=(0,), heldout_seeds=(1001,), jobs=1, peers=False, methods=METHODS,
                        max_samples=N, timing_repeats=3, scenario_list=(nom, other, switching))
    out = tmp_path_factory.mktemp("protocols")
    return compare(out, settings, progress=None), settings, out


def test_every_method_has_one_row_per_scenario_and_protocol(run):
    result, settings, _ = run
    keys = [(r.protocol, r.scenario, r.method) for r in result["rows"]]
    assert len(keys) == len(set(keys)) == 2 * 3 * len(METHODS)


def test_once_scores_the_nominal_parameters_unchanged_on_the_other_scenarios(run):
    result, settings, _ = run
    rows = result["rows"]
    nom = nominal(H, N)
    for m in METHODS:
        tuned = next(r for r in rows if r.protocol == "oracle" and r.scenario == nom.name and r.method == m)
        for r in rows:
            if r.protocol != "once" or r.method != m:
                continue
            assert r.tuned_on == nom.name
            assert r.params == tuned.params
            spec = next(s for s in settings.scenario_list if s.name == r.scenario)
            # Re-score independently: the same parameters on the held-out seed give the same J, bit for bit.
            method = registry(peers=False).get(m)
            j = score(method, generate(spec, settings.heldout_seeds[0]), tuned.params)
            assert r.score_heldout == j
    # On the nominal scenario itself the once row is the oracle row.
    for m in METHODS:
        a = next(r for r in rows if r.protocol == "oracle" and r.scenario == nom.name and r.method == m)
        b = next(r for r in rows if r.protocol == "once" and r.scenario == nom.name and r.method == m)
        assert a.score_heldout == b.score_heldout and a.params == b.params


def test_oracle_tunes_each_scenario_on_its_own(run):
    result, settings, _ = run
    method = registry(peers=False).get("baseline-kalman")
    rows = [r for r in result["rows"] if r.protocol == "oracle" and r.method == method.name]
    assert {r.tuned_on for r in rows} == {r.scenario for r in rows}
    for r in rows:
        # Its training J is the score of its parameters on that scenario's own training seed.
        spec = next(s for s in settings.scenario_list if s.name == r.scenario)
        assert r.score_train == score(method, generate(spec, settings.train_seeds[0]), r.params)


def test_ratios_are_one_for_the_best_oracle_method_and_above_for_the_rest(run):
    result, _, _ = run
    rows = result["rows"]
    for sc in {r.scenario for r in rows}:
        orc = [r for r in rows if r.scenario == sc and r.protocol == "oracle" and r.status == "ok"]
        assert min(r.ratio_to_best_oracle for r in orc) == 1.0
        for r in rows:
            if r.scenario == sc and r.status == "ok":
                if r.protocol == "oracle":
                    assert r.ratio_to_best_oracle >= 1.0
        # once can only be worse than (or equal to) oracle up to the tuning's own luck on held-out seeds:
        # on the nominal scenario both are the same row.
    rk = {d.method: d for d in ranking(rows)}
    naive = rk["naive-difference"].protocols
    assert naive["once"].median == naive["oracle"].median   # not tuned


def test_a_tuned_method_a_time_limit_skipped_says_so_and_is_not_called_untuned(run):
    result, _, _ = run
    rows = result["rows"]
    # baseline-kalman's rows as a peer whose every tuning the time limit skipped (what compare writes then).
    skipped = [replace(r, method="kalman-skipped", status="skipped", reason="... > the 30 s limit per tuning",
                       ratio_to_best_oracle=math.nan) for r in rows if r.method == "baseline-kalman"]
    rk = {d.method: d for d in ranking(list(rows) + skipped)}
    n = sum(r.protocol == "oracle" for r in skipped)
    assert n > 0 and rk["kalman-skipped"].tunings == 0
    assert rk["kalman-skipped"].tunings_text() == f"none: skipped on {n} (time limit)"
    assert rk["naive-difference"].tunings_text() == "not tuned"
    tuned = rk["baseline-kalman"]
    assert tuned.skipped == 0 and tuned.tunings_text() == f"{tuned.converged}/{tuned.tunings}"
    # One oracle tuning skipped beside tunings that ran: both counts, in the text too.
    one = replace(next(r for r in skipped if r.protocol == "oracle"), method="baseline-kalman")
    part = {d.method: d for d in ranking([r for r in rows if not (r.method == one.method and r.scenario == one.scenario
                                                                  and r.protocol == one.protocol)] + [one])}
    k = part["baseline-kalman"]
    assert (k.skipped, k.tunings) == (1, tuned.tunings - 1) and k.tunings > 0
    assert k.tunings_text() == f"{k.converged}/{k.tunings}, skipped on 1 (time limit)"


def test_report_has_both_protocols_and_the_convergence_columns(run):
    _, _, out = run
    text = (out / "report.md").read_text()
    for needle in ("## Ranking", "once median", "oracle median", "## Convergence of the tunings",
                   "## once: worst ratio per noise condition", "switching"):
        assert needle in text, needle
    header = (out / "results.csv").read_text().splitlines()[0].split(",")
    for col in ("protocol", "tuned_on", "ratio_to_best_oracle", "j25", "j50", "j100", "converged",
                "planned_evaluations", "tune_cpu_seconds"):
        assert col in header


def test_the_summary_tables_are_the_ranking_and_the_once_ratios_of_the_rows(run):
    from sidiff_lab.report import _g, _mark
    result, _, out = run
    text = (out / "report.md").read_text()
    start = text.index("## Summary")
    summary = text[start:text.index("\n## ", start + 1)]      # up to the next section
    lines = [ln for ln in summary.splitlines() if ln.startswith("| ")]
    by_method = {d.method: d for d in ranking(result["rows"])}
    for m in METHODS:                   # every one is causal: one row in each table
        first, second = [ln for ln in lines if ln.startswith(f"| {m} |")]
        d = by_method[m]
        assert f"| {_g(d.protocols['oracle'].median)} / {_g(d.protocols['oracle'].worst)} |" in first
        # The second table: the once ratios on the sines at this h, column by column (nominal first).
        cells = [c.strip() for c in second.strip("|").split("|")][1:]
        nom, other, switching = _specs()
        want = [next(r for r in result["rows"] if r.protocol == "once" and r.method == m
                     and r.scenario == sp.name) for sp in (nom, other, switching)]
        assert cells == ([_g(r.ratio_to_best_oracle) + _mark(r) for r in want]
                         + [_g(max(r.ratio_to_best_oracle for r in want))])
    assert "σ 0.0001 (nominal)" in summary


def _result_row(**fields):
    """A results row with the given fields, the others those of a small made-up scenario."""
    base = dict(protocol="oracle", tuned_on="s", method="m", family="baseline", causal=True, library="",
                scenario="s", signal="sines", noise="white", noise_std_m=1e-4, quantisation_m=0.0, h_s=H,
                duration_s=60.0, window_from_s=6.0, n_samples=300, budget=10, tuned=True, timed="C++ process()",
                status="ok")
    return ResultRow(**{**base, **fields})


def test_add_ratios_uses_causal_oracle_rows_only():
    rows = [
        _result_row(protocol="oracle", causal=True, status="ok", score_heldout=2.0),
        _result_row(protocol="oracle", causal=False, status="ok", score_heldout=0.5),
        _result_row(protocol="once", causal=True, status="ok", score_heldout=1.0),
        _result_row(protocol="oracle", causal=True, status="failed", score_heldout=0.1),
    ]
    add_ratios(rows)
    assert [r.ratio_to_best_oracle for r in rows[:3]] == [1.0, 0.25, 0.5]
    assert math.isnan(rows[3].ratio_to_best_oracle)


def _row(method, scenario, signal, noise, sigma, h, ratio, protocol="once", tuned_on="", j=None, lag=0.5):
    return _result_row(method=method, scenario=scenario, signal=signal, noise=noise, noise_std_m=sigma, h_s=h,
                       protocol=protocol, causal=True, status="ok", tuned_on=tuned_on or scenario,
                       ratio_to_best_oracle=ratio, score_heldout=ratio if j is None else j, j_lag=lag,
                       j_noise=1.0 - lag, tuned=True, converged=True)


def test_the_target_table_covers_its_grid_only_and_splits_by_h():
    rows = [
        _row("m", "sines_h0.02_noise1e-05", "sines", "white", 1e-5, 0.02, 2.0),
        _row("m", "chirp_h0.02_noise0.001", "chirp", "white", 1e-3, 0.02, 4.0, lag=0.9),
        _row("m", "sines_h0.02_switching", "sines", "switching", 1e-3, 0.02, 1.0),
        _row("m", "stickslip_h0.2_noise0.0001", "stickslip", "white", 1e-4, 0.2, 3.0),
        # off the grid: the bench, σ = 0, quantisation, dropouts, and the oracle protocol
        _row("m", "bench_h0.02_noise1e-05", "bench", "white", 1e-5, 0.02, 100.0),
        _row("m", "sines_h0.02_noise0", "sines", "white", 0.0, 0.02, 100.0),
        _row("m", "sines_h0.02_quant1e-05", "sines", "quantisation", 0.0, 0.02, 100.0),
        _row("m", "sines_h0.02_dropouts0.0001", "sines", "dropouts", 1e-4, 0.02, 100.0),
        _row("m", "sines_h0.02_noise0.001", "sines", "white", 1e-3, 0.02, 100.0, protocol="oracle"),
        # a second method, better in median
        _row("n", "sines_h0.02_noise1e-05", "sines", "white", 1e-5, 0.02, 1.5),
    ]
    (n, m) = target_table(rows)
    assert (n.method, m.method) == ("n", "m")
    assert m.n == 4 and m.missing == 0
    assert m.median == 2.5 and m.worst == 4.0 and m.worst_scenario == "chirp_h0.02_noise0.001"
    assert (m.by_h[0.02], m.by_h[0.2][0]) == ((2.0, 4.0), 3.0)
    assert list(m.by_h) == [0.2, 0.02]                 # the longest h first
    assert m.lag_share == pytest.approx(0.5)           # median of 0.5, 0.9, 0.5, 0.5


def test_the_nominal_ratio_is_against_the_constant_theta_cascade_tuned_there():
    rows = [_row("sidiff-case1", "nom", "sines", "white", 1e-4, 0.02, 1.0, j=0.2),
            _row("sidiff-scaled", "nom", "sines", "white", 1e-4, 0.02, 1.2, j=0.25),
            _row("sidiff-scaled", "other", "sines", "white", 1e-3, 0.02, 1.2, tuned_on="nom", j=9.0)]
    got = {(d.method, d.scenario): d.ratio for d in nominal_against_constant_theta(rows)}
    assert got == {("sidiff-case1", "nom"): 1.0, ("sidiff-scaled", "nom"): pytest.approx(1.25)}


# -- convergence ----------------------------------------------------------------

def test_the_convergence_rule():
    assert converged(1.0, 0.99)                  # 1 % better over the last half
    assert not converged(1.0, 0.97)              # 3 %
    assert not converged(math.nan, 0.5)
    assert not converged(1.0, 1.0, generations=2)  # too few generations to tell
    assert converged(1.0, 1.0, generations=10)
    hist = [5.0, 4.0, 4.0, 3.0, 3.0, 3.0, 2.0, 2.0]
    assert (best_at(hist, 0.25), best_at(hist, 0.5), best_at(hist, 1.0)) == (4.0, 3.0, 2.0)


def test_an_under_budgeted_tuning_is_flagged_not_converged_and_a_full_one_converged():
    spec = nominal(H, N)
    train = [generate(spec, 0)]
    reg = registry(peers=False)
    # sidiff with every parameter free (16 of them) and 2 generations of 5: far from converged.
    starved = tune(reg.get("sidiff-case2"), train, Budget(population=5, generations=2, max_seconds=math.inf))
    assert starved.status == "ok" and starved.evaluations == 10
    assert starved.converged is False            # two generations: never called converged
    # Ten generations of a 5-member population on 16 parameters: still improving by more than 2 %.
    short = tune(reg.get("sidiff-case2"), train, Budget(population=5, generations=10, max_seconds=math.inf))
    assert short.evaluations == 50 and short.j50 > 1.02 * short.j100 and short.converged is False
    # The Kalman filter has two parameters: the lab's default rule converges on it.
    full = tune(reg.get("baseline-kalman"), train, Budget(max_seconds=math.inf))
    assert full.converged is True and full.evaluations >= full.planned
    assert full.j25 >= full.j50 >= full.j100 == full.score_train


def test_the_scaled_budget_grows_with_the_dimension_and_extends_to_convergence():
    b = Budget()
    # Two parameters: the floor, rounded up to whole generations of the smallest population.
    pop2 = b.plan(2)[0]
    assert pop2 == b.pop_min and b.min_evaluations <= b.planned(2) < b.min_evaluations + pop2
    assert b.planned(16) >= 16 * b.per_dim
    assert b.most(16) >= b.extend * b.planned(16) - b.plan(16)[0]
    fixed = Budget(population=7, generations=3)
    assert fixed.planned(16) == fixed.most(16) == 21


def test_theta_is_searched_in_log_one_minus_theta():
    space = sidiff_space(0.002, adaptive=False)
    theta = next(p for p in space if p.name == "stages.a.theta")
    assert theta.log1m and theta.high == 0.9999
    x = encode((theta,), {"stages.a.theta": 0.999})
    assert x[0] == pytest.approx(-3.0)
    assert decode((theta,), x)["stages.a.theta"] == pytest.approx(0.999)
    # Every parameter the user can set on a stage is in the space (Case 2).
    names = {p.name for p in sidiff_space(0.02, adaptive=True)}
    for st in "ab":
        assert {f"stages.{st}.{k}" for k in ("lambda1", "lambda2", "alpha")} | {
            f"stages.{st}.adaptation.{k}" for k in ("gain", "epsilon", "tau", "theta_max", "hp_cutoff_hz")} <= names
    # ... each named by its configuration field's JSON path.
    from sidiff.config import Config
    assert names <= set(Config.field_paths())
    # λ bounds follow h: finer sampling reaches larger gains.
    l1 = {h: next(p for p in sidiff_space(h, False) if p.name == "stages.a.lambda1").high for h in (0.2, 0.002)}
    assert l1[0.002] == 100 * l1[0.2]


def test_every_point_of_the_sidiff_space_is_a_valid_configuration():
    from sidiff.config import preset
    from sidiff.tuning.spaces import sidiff_config
    rng = np.random.default_rng(0)
    for h in (0.2, 0.02, 0.002):
        for adaptive in (False, True):
            space = sidiff_space(h, adaptive)
            lo_hi = bounds(space)
            corners = [[a for a, _b in lo_hi], [b for _a, b in lo_hi]]
            for x in corners + [[rng.uniform(a, b) for a, b in lo_hi] for _ in range(20)]:
                base = preset("paper-adaptive" if adaptive else "paper-constant")
                sidiff_config(base, decode(space, x), h)      # raises ConfigError if not valid


def test_a_dask_cluster_gives_the_same_rows_as_the_serial_run(run, tmp_path):
    import distributed  # noqa: F401  (Debian's python3-distributed, installed by `make deps`: no skip)
    result, settings, _ = run
    dask = compare(tmp_path, replace(settings, executor="dask", jobs=2), progress=None)

    def key(rows):
        return {(r.protocol, r.scenario, r.method): (r.status, r.score_heldout, r.params)
                for r in rows}
    assert key(dask["rows"]) == key(result["rows"])


def test_the_naive_floor_holds_the_last_good_sample_over_dropouts():
    from sidiff_lab.twice import hold_last as _hold_last
    y = np.array([np.nan, 1.0, np.nan, np.inf, 3.0, -np.inf])
    np.testing.assert_array_equal(_hold_last(y), [0.0, 1.0, 1.0, 1.0, 3.0, 3.0])
    v, a = registry(peers=False).get("naive-difference").run(y, 0.5, {})
    assert np.all(np.isfinite(v)) and np.all(np.isfinite(a))
    np.testing.assert_array_equal(v, [0.0, 2.0, 0.0, 0.0, 4.0, 0.0])


def test_the_error_splits_into_lag_and_noise_parts():
    from sidiff_lab.compare import _heldout
    method = registry(peers=False).get("baseline-kalman")
    nom = nominal(H, N)
    clean = ScenarioSpec("sines", 0.0, H, nom.duration_s, nom.steady_from_s)
    settings = Settings(heldout_seeds=(1001,))
    # Noise-free: the whole error is the dynamics' (lag and bias), nothing comes from noise.
    o = _heldout(method, clean, {}, settings)
    assert o["j_noise"] == 0.0 and o["j_lag"] == o["score_heldout"]
    # With noise the lag part is the same (same shape of signal, same estimator) and the noise part is not 0.
    n = _heldout(method, nom, {}, settings)
    assert n["j_lag"] == o["j_lag"] and n["j_noise"] > 0.0
    # The Kalman filter is linear: the error is the sum of the parts but for a cross term of zero mean,
    # whose size over one run is bounded by 2 sqrt(J_lag J_noise) (Cauchy–Schwarz).
    assert abs(n["score_heldout"] - n["j_lag"] - n["j_noise"]) <= 2 * math.sqrt(n["j_lag"] * n["j_noise"])


def _toy(name, space, runner, default):
    """A method whose runner is ``runner(y, params)``: the tuner's bookkeeping on a known J."""
    from sidiff.tuning.method import Method
    return Method(name, "reference", True, "test", lambda h: space, lambda h: dict(default),
                  lambda h, p: (lambda y: runner(y, p)))


def test_a_small_finite_space_is_searched_exhaustively_and_finds_the_optimum():
    from sidiff.tuning.method import Param
    from sidiff.tuning.tuner import finite_points
    spec = nominal(H, N)
    train = [generate(spec, 0)]
    space = (Param("k", 1, 20, integer=True, log=True),)
    # velocity off by (k − 7): J is smallest at k = 7 and nowhere else.
    m = _toy("offset", space, lambda y, p: (np.full(y.shape, p["k"] - 7.0), np.zeros(y.shape)), {"k": 1.0})
    assert len(finite_points(space)) == 20
    res = tune(m, train, Budget(max_seconds=math.inf))
    assert res.params == {"k": 7.0} and res.converged is True
    assert res.evaluations == res.planned == 20 and "exhaustive" in res.notes[0]
    # A real parameter makes the space infinite: no exhaustive search.
    assert finite_points(space + (Param("x", 0.0, 1.0),)) is None


def _revisits(res):
    """Evaluations that revisited a scored point, from the tuner's note (0 without one)."""
    note = next((n for n in res.notes if "revisited a scored point" in n), "0 of")
    return int(note.split(" of ")[0])


def test_a_collapsed_population_restarts_and_revisited_points_are_not_run_again():
    from sidiff.tuning.method import Param
    spec = nominal(H, N)
    train = [generate(spec, 0)]
    calls = [0]

    def flat(y, p):
        calls[0] += 1
        return np.zeros(y.shape), np.zeros(y.shape)

    # J is the same everywhere, bit for bit (the same zeros scored against the same run): the first population
    # collapses at once (all J equal) on every CPU, whatever the rounding of the mean of equal numbers (the cause
    # of the old failure: with AVX2 NumPy's standard deviation of 12 equal J is 4e-16, not 0, and a zero
    # tolerance never saw the collapse). The search restarts until the planned budget is spent and then stops,
    # converged (no improvement in the last half). No time limit: the run is driven by its counts alone.
    m = _toy("flat", (Param("x", 0.0, 1.0),), flat, {"x": 0.5})
    res = tune(m, train, Budget(max_seconds=math.inf))
    assert res.status == "ok" and res.converged is True
    pop = Budget().plan(1)[0]
    assert res.planned <= res.evaluations < res.planned + 2 * pop
    restarts = next(n for n in res.notes if "restart" in n)
    # Each run of differential evolution is its initial population and one generation (then collapsed): the
    # planned 504 evaluations are 21 such runs, 20 of them restarts.
    assert restarts.startswith(f"{res.planned // (2 * pop) - 1} restart(s)")
    # Each restart's first member is the best point so far, already scored: a revisit, not a call. Every call
    # but the default's probe is a point scored for the first time.
    assert _revisits(res) >= 20
    assert calls[0] == 1 + res.evaluations - _revisits(res)
    # An integer space too large for an exhaustive search (100,000 points > the most evaluations): DE
    # converges on k = 7000 and revisits points there, which are scored once.
    calls[0] = 0

    def offset(y, p):
        calls[0] += 1
        return np.full(y.shape, (p["k"] - 7000.0) * 1e-3), np.zeros(y.shape)

    big = _toy("offset-int", (Param("k", 1, 100000, integer=True),), offset, {"k": 1.0})
    res = tune(big, train, Budget(max_seconds=math.inf))
    assert Budget().most(1) < 100000
    assert _revisits(res) > 0 and calls[0] == 1 + res.evaluations - _revisits(res)


def test_a_population_collapses_when_its_j_agree_to_rounding():
    """Equal J up to a few ulps (what sums of equal numbers give on some CPUs) is a collapse on every CPU."""
    from sidiff.tuning.method import Param
    spec = nominal(H, N)
    train = [generate(spec, 0)]
    # The velocity error is 1 + 1e-15 x: J differs between members by ~1e-15 relative, below COLLAPSED_RTOL
    # (1e-12), and never equals bit for bit (a zero tolerance would never call it collapsed).
    m = _toy("nearly-flat", (Param("x", 0.0, 1.0),), lambda y, p: (np.full(y.shape, 1.0 + 1e-15 * p["x"]),
                                                                    np.zeros(y.shape)), {"x": 0.5})
    res = tune(m, train, Budget(max_seconds=math.inf))
    assert any("restart" in n for n in res.notes) and res.converged is True


def test_a_tuning_that_runs_out_of_time_before_its_plan_is_skipped_not_ranked():
    from sidiff.tuning.method import Param
    spec = nominal(H, N)
    train = [generate(spec, 0)]
    cost = {"x": 0.0}
    fake = clock.ManualClock()

    def slow_off_default(y, p):
        # The default is free, so the first probe does not predict the cost; the others get slower and
        # slower (2, 4, 6, ... ms on the manual clock), so the projection from the first tenth does not
        # predict it either.
        if p["x"] != 0.5:
            cost["x"] += 0.002
            fake.advance(cost["x"])
        return np.zeros(y.shape), np.zeros(y.shape)

    m = _toy("slow", (Param("x", 0.0, 1.0),), slow_off_default, {"x": 0.5})
    with clock.use(fake):
        res = tune(m, train, Budget(max_seconds=0.3))
    # 0.3 s: 0.002 k (k + 1) / 2 passes it at the 17th costly evaluation (0.306 s); the 18th is not run.
    assert res.status == "skipped" and res.converged is False and res.evaluations < res.planned
    assert "limit per tuning was spent" in res.reason
    assert res.cpu_seconds == pytest.approx(0.002 * 17 * 18 / 2, rel=1e-9)     # sums of exact steps: rounding only
    assert res.evaluations == 18           # the default (scored again as the first member) and 17 costly ones


def test_a_tuning_whose_first_tenth_projects_past_the_limit_stops_there():
    from sidiff.tuning.method import Param
    spec = nominal(H, N)
    train = [generate(spec, 0)]
    fake = clock.ManualClock()

    def slow_off_default(y, p):
        if p["x"] != 0.5:
            fake.advance(0.01)
        return np.zeros(y.shape), np.zeros(y.shape)

    m = _toy("steady", (Param("x", 0.0, 1.0),), slow_off_default, {"x": 0.5})
    budget = Budget(max_seconds=2.0)
    with clock.use(fake):
        res = tune(m, train, budget)
    # 504 planned at 0.01 s is ~5 s > 2 s: known after a tenth of the plan (50 points, 0.49 s), not after 2 s.
    assert res.status == "skipped" and res.converged is False
    assert "the plan would take" in res.reason
    # 50 points scored (the default, free, and 49 at 0.01 s), then the projection refuses the next one; the
    # evaluations also count the revisits of the restarts (the flat J collapses the population).
    assert res.cpu_seconds == pytest.approx(0.49, rel=1e-9)     # sums of exact steps: rounding only
    assert res.planned // 10 <= res.evaluations == res.planned // 10 + _revisits(res)


def test_the_time_limit_counts_cpu_time_not_waiting():
    import time as _time
    from sidiff.tuning.method import Param
    # The clock: sleeping costs the process no CPU time (on any machine, loaded or not: waiting is not running).
    c0 = clock.cpu_seconds()
    _time.sleep(0.2)
    assert clock.cpu_seconds() - c0 < 0.1
    # The tuner reads no other clock: on a manual clock that never moves, evaluations that wait 50 ms each
    # (1.2 s of wall time in all, more than the 1 s limit) are all run.
    spec = nominal(H, N)
    train = [generate(spec, 0)]

    def waits(y, p):
        _time.sleep(0.05)              # a busy machine: wall time passes, this process's CPU time does not
        return np.zeros(y.shape), np.zeros(y.shape)

    m = _toy("waits", (Param("x", 0.0, 1.0),), waits, {"x": 0.5})
    with clock.use(clock.ManualClock()):
        res = tune(m, train, Budget(per_dim=10, min_evaluations=24, extend=1.0, max_seconds=1.0))
    assert res.status == "ok" and res.evaluations >= 24 and res.seconds > 1.0
    assert res.cpu_seconds == 0.0
