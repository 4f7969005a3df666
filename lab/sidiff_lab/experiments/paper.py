# SPDX-License-Identifier: MIT
"""The paper's experiment (Section V) on the simulated bench.

The bench tracks y_ref = 0.04 sin(0.15 t) m under a disturbance force; the
measured position, sampled at h = 0.2 s, goes through the cascade in Case 1
(``paper-constant``) and Case 2 (``paper-adaptive``), and beside them with the
project's scaled law (the ``scaled`` preset at the run's h, docs/spec.md
§4.1), which is not the paper's, and the untuned kalman_bank (the ``robust`` preset). The paper's index is
SSE = (1/n) Σ e² over the steady-state window (default t ≥ 20 s), for the
velocity (z2^a and z1^b) and the acceleration (z2^b), against the reference
derivatives (as the paper does, assuming perfect tracking) and against the
true plant states (what the simulation allows in addition).

Whether Case 2 beats Case 1 is a finding of the run, not an input: nothing
here is tuned to make it come out.
"""

from __future__ import annotations

import json
import platform
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from sidiff.baselines import default_config, make as make_baseline
from sidiff.cascade import Cascade
from sidiff.config import Config, preset
from sidiff.trace import Trace

from ..metrics import sse
from . import CaseResult
from ..plant import BenchParams, BenchRun, ControllerParams, SampledRun, Scenario, SensorParams, sample_run, simulate

__all__ = ["CaseResult", "Experiment", "SampledRun", "bank_sse", "sample_run", "sse_table", "run_cases", "reproduce"]

CASES = {"constant": "paper-constant", "adaptive": "paper-adaptive", "scaled": "scaled"}
#: The sensor whose noise changes mid-run: σ from ... to ... m at the middle of the SSE window.
SWITCH_NOISE_M = (1e-5, 1e-3)
#: Noise levels of the sweep (σ of the sensor noise, m); quantisation stays at its default.
SWEEP_NOISE_M = (2e-6, 2e-5, 1e-4)


def sse_table(trace: Trace, s: SampledRun, steady_from_s: float) -> Dict[str, Dict[str, float]]:
    """SSE of z2_a, z1_b (velocity) and z2_b (acceleration) against the
    reference derivatives and against the true states, over t ≥ steady_from_s.

    Parameters
    ----------
    trace : Trace
        The cascade's output on ``s.y``.
    s : SampledRun
        The run it was computed on.
    steady_from_s : float
        Start of the window, s.

    Returns
    -------
    dict
        ``{"reference"|"truth": {"velocity_z2a", "velocity_z1b", "acceleration": SSE}}``.
    """
    return _sse_against(s, steady_from_s, trace.z2_a, trace.z1_b, trace.z2_b)


def _sse_against(s: SampledRun, steady_from_s: float, v_a: npt.NDArray[np.float64], v_b: npt.NDArray[np.float64],
                 acc: npt.NDArray[np.float64]) -> Dict[str, Dict[str, float]]:
    """SSE of two velocity estimates and an acceleration estimate against the reference and the truth."""
    m = s.t >= steady_from_s
    out = {}
    for against, (v, a) in {"reference": (s.v_ref, s.a_ref), "truth": (s.v_true, s.a_true)}.items():
        out[against] = {"velocity_z2a": sse((v_a - v)[m]), "velocity_z1b": sse((v_b - v)[m]),
                        "acceleration": sse((acc - a)[m])}
    return out


def bank_sse(s: SampledRun, steady_from_s: float) -> Dict[str, Dict[str, float]]:
    """The untuned ``kalman_bank`` (docs/spec.md §10, not a cascade) on the run, in :func:`sse_table`'s layout:
    its one velocity in both velocity columns.

    Parameters
    ----------
    s : SampledRun
        The run, the bank's input.
    steady_from_s : float
        As in :func:`sse_table`.

    Returns
    -------
    dict
        As :func:`sse_table`'s.
    """
    tr = make_baseline(default_config("kalman_bank", s.h)).process(s.y)
    return _sse_against(s, steady_from_s, tr.velocity, tr.velocity, tr.acceleration)


def run_cases(s: SampledRun, steady_from_s: float, configs: Optional[Dict[str, Config]] = None) -> Dict[str, CaseResult]:
    """Run each configuration's cascade on the sampled run and score it.

    Parameters
    ----------
    s : SampledRun
        The run.
    steady_from_s : float
        Start of the SSE window, s.
    configs : dict of str to Config, optional
        Case name → configuration (default: the presets of ``CASES``).

    Returns
    -------
    dict of str to CaseResult
        One result per case.

    Raises
    ------
    ValueError
        If a configuration's ``h`` differs from the run's.
    """
    configs = configs or {name: preset(p, h=s.h) if p == "scaled" else preset(p) for name, p in CASES.items()}
    out = {}
    for name, cfg in configs.items():
        if abs(cfg.h - s.h) > 1e-12:
            raise ValueError(f"{name}: configuration h = {cfg.h} differs from the sampling period {s.h}")
        tr = Cascade(cfg).process(s.y)
        out[name] = CaseResult(name, cfg, tr, sse_table(tr, s, steady_from_s))
    return out


@dataclass
class Experiment:
    """Settings of ``reproduce``.

    Attributes
    ----------
    bench : BenchParams
        The simulated plant.
    controller : ControllerParams
        Its position controller.
    sensor : SensorParams
        The position sensor of the main runs.
    scenario : Scenario
        What the bench does.
    h : float
        Sampling period of the differentiator, s.
    steady_from_s : float
        Start of the SSE window, s.
    seeds : tuple of int
        Noise seeds (Monte-Carlo), at least one.
    sweep_noise_m : tuple of float
        Sensor noise levels of the sweep, m.
    """

    bench: BenchParams = field(default_factory=BenchParams)
    controller: ControllerParams = field(default_factory=ControllerParams)
    sensor: SensorParams = field(default_factory=SensorParams)
    scenario: Scenario = field(default_factory=Scenario)
    h: float = 0.2
    steady_from_s: float = 20.0
    seeds: Tuple[int, ...] = (0,)
    sweep_noise_m: Tuple[float, ...] = SWEEP_NOISE_M


def _stats(values: List[float]) -> Dict[str, float]:
    a = np.array(values)
    return {"mean": float(a.mean()), "std": float(a.std(ddof=1)) if a.size > 1 else 0.0,
            "min": float(a.min()), "max": float(a.max())}


def _aggregate(per_seed: List[Dict[str, Dict[str, Dict[str, float]]]]) -> Dict[str, Any]:
    """Mean/std/min/max over seeds of every SSE figure."""
    out: Dict[str, Any] = {}
    for case in per_seed[0]:
        out[case] = {}
        for against in per_seed[0][case]:
            out[case][against] = {m: _stats([r[case][against][m] for r in per_seed]) for m in per_seed[0][case][against]}
    return out


def _noise_run(exp: Experiment, sensor: SensorParams, seed: int) -> Tuple[BenchRun, SampledRun, Dict[str, CaseResult]]:
    run = simulate(bench=exp.bench, controller=exp.controller, sensor=sensor, scenario=exp.scenario, seed=seed)
    s = sample_run(run, exp.h)
    return run, s, run_cases(s, exp.steady_from_s)


def reproduce(exp: Experiment, out_dir: Union[str, Path], command: str = "", figures: bool = True) -> Dict[str, Any]:
    """Run the experiment; write figures, summary.md, summary.json and signals.csv into out_dir.

    Parameters
    ----------
    exp : Experiment
        The settings (at least one seed).
    out_dir : str or Path
        Output folder, created if needed (also gets bench.csv, the 1 kHz log
        of the first seed).
    command : str, optional
        The command line, recorded in the summary.
    figures : bool, optional
        Draw Figs. 4–12 (default True).

    Returns
    -------
    dict
        The summary written to summary.json (SSE per seed and their
        statistics, normalised SSE, mean θ, noise sweep, settings, timing).

    Raises
    ------
    ValueError
        If ``exp.seeds`` is empty.
    """
    out_dir = Path(out_dir)
    if not exp.seeds:
        raise ValueError("seeds: at least one seed is needed")
    out_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    per_seed: List[Dict[str, Dict[str, Dict[str, float]]]] = []
    bank_per_seed: List[Dict[str, Dict[str, Dict[str, float]]]] = []
    timings: List[float] = []
    first: Optional[Tuple[BenchRun, SampledRun, Dict[str, CaseResult]]] = None
    for seed in exp.seeds:
        ts = time.perf_counter()
        run, s, cases = _noise_run(exp, exp.sensor, seed)
        timings.append(time.perf_counter() - ts)
        per_seed.append({name: c.sse for name, c in cases.items()})
        bank_per_seed.append({"kalman_bank": bank_sse(s, exp.steady_from_s), "constant": cases["constant"].sse})
        if first is None:
            first = (run, s, cases)
    assert first is not None  # exp.seeds is not empty
    run, s, cases = first
    theta = {name: {"theta_a_mean": float(np.mean(c.trace.theta_a[s.t >= exp.steady_from_s])),
                    "theta_b_mean": float(np.mean(c.trace.theta_b[s.t >= exp.steady_from_s]))}
             for name, c in cases.items()}
    sweep = []
    window = s.t >= exp.steady_from_s

    def theta_mean(rows: List[Dict[str, CaseResult]], case: str, col: str) -> float:
        return float(np.mean([np.mean(getattr(r[case].trace, col)[window]) for r in rows]))
    for sigma in exp.sweep_noise_m:
        sensor = replace(exp.sensor, noise_std_m=sigma)
        rows = [_noise_run(exp, sensor, seed)[2] for seed in exp.seeds]
        agg = _aggregate([{n: c.sse for n, c in r.items()} for r in rows])
        sweep.append({"noise_std_m": sigma, "quantisation_m": sensor.quantisation_m, "sse": agg,
                      "theta_a_mean": theta_mean(rows, "adaptive", "theta_a"),
                      "theta_b_mean": theta_mean(rows, "adaptive", "theta_b"),
                      "scaled_theta_a_mean": theta_mean(rows, "scaled", "theta_a"),
                      "scaled_theta_b_mean": theta_mean(rows, "scaled", "theta_b")})
    # The sensor whose noise level changes in the middle of the SSE window (docs/lab.md's bench "switching").
    change_s = 0.5 * (exp.steady_from_s + exp.scenario.duration_s)
    switching = replace(exp.sensor, noise_std_m=SWITCH_NOISE_M[0], noise_std_after_m=SWITCH_NOISE_M[1],
                        noise_change_s=change_s)
    switch_rows = [_noise_run(exp, switching, seed)[2] for seed in exp.seeds]
    summary = {
        "command": command,
        "seeds": list(exp.seeds),
        "noise_std_m": exp.sensor.noise_std_m,
        "quantisation_m": exp.sensor.quantisation_m,
        "h_s": exp.h,
        "steady_from_s": exp.steady_from_s,
        "sse": per_seed[0] if len(exp.seeds) == 1 else {c: {a: {m: v["mean"] for m, v in d.items()} for a, d in ag.items()}
                                                         for c, ag in _aggregate(per_seed).items()},
        "sse_per_seed": per_seed,
        "sse_stats": _aggregate(per_seed),
        "normalised_sse": _normalised(per_seed),
        "normalised_sse_scaled": _normalised(per_seed, "scaled"),
        "sse_stats_kalman_bank": _aggregate(bank_per_seed)["kalman_bank"],
        "normalised_sse_kalman_bank": _normalised(bank_per_seed, "kalman_bank"),
        "switching_sensor": {"noise_std_m": list(SWITCH_NOISE_M), "change_s": change_s,
                             "sse": _aggregate([{n: c.sse for n, c in r.items()} for r in switch_rows])},
        "theta": theta,
        "tracking_rms_m": run.tracking_rms(5.0),
        "noise_sweep": sweep,
        "config": {name: c.config.to_dict() for name, c in cases.items()},
        "bench": asdict(exp.bench),
        "controller": asdict(exp.controller),
        "sensor": asdict(exp.sensor),
        "scenario": asdict(exp.scenario),
        "timing_s": {"simulation_per_seed": timings, "total": time.perf_counter() - t0},
        "python": platform.python_version(),
    }
    _write_csv(out_dir / "signals.csv", s, cases)
    _write_bench_csv(out_dir / "bench.csv", run)
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    text = summary_markdown(summary)
    if figures:
        from .figures import captions, paper_figures
        paper_figures(out_dir, run, s, cases, summary)
        text += "\n" + captions()
    (out_dir / "summary.md").write_text(text, encoding="utf-8")
    return summary


def _normalised(per_seed: List[Dict[str, Dict[str, Dict[str, float]]]],
                case: str = "adaptive") -> Dict[str, Dict[str, float]]:
    """Fig. 5: a case's SSE over Case 1's (Case 1 = 1), mean over seeds (Case 2 by default)."""
    out = {}
    for against in ("reference", "truth"):
        out[against] = {m: float(np.mean([r[case][against][m] / r["constant"][against][m] for r in per_seed]))
                        for m in ("velocity_z2a", "velocity_z1b", "acceleration")}
    return out


def _write_csv(path: Path, s: SampledRun, cases: Dict[str, CaseResult]) -> None:
    cols = {"t": s.t, "y_meas": s.y, "y_ref": s.y_ref, "v_ref": s.v_ref, "a_ref": s.a_ref,
            "y_true": s.y_true, "v_true": s.v_true, "a_true": s.a_true}
    for name, c in cases.items():
        for col in ("z1_a", "z2_a", "z1_b", "z2_b", "theta_a", "theta_b", "r_a", "r_b", "hp_a", "hp_b"):
            cols[f"{name}_{col}"] = getattr(c.trace, col)
    table = np.column_stack(list(cols.values()))
    with open(path, "w", encoding="ascii", newline="\n") as fh:
        fh.write(",".join(cols) + "\n")
        np.savetxt(fh, table, fmt="%.17g", delimiter=",")


def _write_bench_csv(path: Path, run: BenchRun) -> None:
    """The 1 kHz log of the first seed: true states, pressures, u, F_ext, measurement."""
    from ..plant.model import LOG_NAMES
    table = np.column_stack([getattr(run, n) for n in LOG_NAMES])
    with open(path, "w", encoding="ascii", newline="\n") as fh:
        fh.write(",".join(LOG_NAMES) + "\n")
        np.savetxt(fh, table, fmt="%.10g", delimiter=",")


def summary_markdown(summary: Dict[str, Any]) -> str:
    """The summary as the Markdown text of summary.md.

    Parameters
    ----------
    summary : dict
        As returned by :func:`reproduce`.

    Returns
    -------
    str
        The SSE tables (mean ± std over seeds), the normalised SSE, the
        noise sweep and the timing.
    """
    seeds = summary["seeds"]
    st = summary["sse_stats"]
    lines = [
        "# The paper's experiment on the simulated bench",
        "",
        f"Command: `{summary['command']}`",
        "",
        f"h = {summary['h_s']} s, SSE = (1/n) Σ e² over t ≥ {summary['steady_from_s']} s, "
        f"sensor noise σ = {summary['noise_std_m']:g} m, quantisation {summary['quantisation_m']:g} m, "
        f"seeds {seeds}; position tracking RMS {summary['tracking_rms_m'] * 1e3:.3f} mm (t ≥ 5 s, seed {seeds[0]}).",
        "",
        "| case | against | SSE velocity z2_a | SSE velocity z1_b | SSE acceleration z2_b |",
        "|---|---|---|---|---|",
    ]
    for case in ("constant", "adaptive", "scaled"):
        for against in ("reference", "truth"):
            d = st[case][against]

            def cell(m: str) -> str:
                return f"{d[m]['mean']:.3e}" + (f" ± {d[m]['std']:.1e}" if len(seeds) > 1 else "")
            lines.append(f"| {case} | {against} | {cell('velocity_z2a')} | {cell('velocity_z1b')} | {cell('acceleration')} |")
    kb = summary["sse_stats_kalman_bank"]
    for against in ("reference", "truth"):
        d = kb[against]
        lines.append(f"| kalman_bank | {against} | {d['velocity_z2a']['mean']:.3e} | (its one velocity) | "
                     f"{d['acceleration']['mean']:.3e} |")
    lines += ["", "`scaled` is not the paper's: the project's scaled law (docs/spec.md §4.1) from the scaled preset "
              "at this h (docs/tuning.md), untuned for this bench. `kalman_bank` is no cascade: the untuned bank "
              "of Kalman lanes (docs/spec.md §10) at its defaults, the robust preset; its velocity is scored "
              "against both of Case 1's velocity columns.", ""]
    lines += ["Normalised SSE (Fig. 5; Case 1 = 1; below 1 means better than the constant θ):", "",
              "| case | against | velocity z2_a | velocity z1_b | acceleration |", "|---|---|---|---|---|"]
    for case, key in (("adaptive", "normalised_sse"), ("scaled", "normalised_sse_scaled"),
                      ("kalman_bank", "normalised_sse_kalman_bank")):
        for against in ("reference", "truth"):
            d = summary[key][against]
            lines.append(f"| {case} | {against} | {d['velocity_z2a']:.3f} | {d['velocity_z1b']:.3f} | "
                         f"{d['acceleration']:.3f} |")
    for against in ("reference", "truth"):
        lines += ["", f"Noise sweep, SSE against the {against if against == 'truth' else 'reference derivatives'} "
                  "(same seeds; ratio = adaptive / constant, below 1: adaptive better):", "",
                  "| σ [m] | q [m] | mean θa | mean θb | SSE vel z2_a const | adapt | ratio | scaled | ratio "
                  "| SSE acc const | adapt | ratio | scaled | ratio |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for row in summary["noise_sweep"]:
            c, a, r = (row["sse"][k][against] for k in ("constant", "adaptive", "scaled"))
            vc, va, vr = (x["velocity_z2a"]["mean"] for x in (c, a, r))
            ac, aa, ar = (x["acceleration"]["mean"] for x in (c, a, r))
            lines.append(f"| {row['noise_std_m']:g} | {row['quantisation_m']:g} | {row['theta_a_mean']:.3f} | "
                         f"{row['theta_b_mean']:.3f} | {vc:.3e} | {va:.3e} | {va / vc:.3f} | {vr:.3e} | {vr / vc:.3f} "
                         f"| {ac:.3e} | {aa:.3e} | {aa / ac:.3f} | {ar:.3e} | {ar / ac:.3f} |")
    sw = summary["switching_sensor"]
    lines += ["", f"Sensor noise σ = {sw['noise_std_m'][0]:g} m, then {sw['noise_std_m'][1]:g} m from "
              f"t = {sw['change_s']:g} s (the middle of the SSE window), same seeds; SSE against the truth:", "",
              "| case | SSE velocity z2_a | ratio to constant | SSE acceleration z2_b | ratio to constant |",
              "|---|---|---|---|---|"]
    base = sw["sse"]["constant"]["truth"]
    for case in ("constant", "adaptive", "scaled"):
        d = sw["sse"][case]["truth"]
        v, acc = d["velocity_z2a"]["mean"], d["acceleration"]["mean"]
        lines.append(f"| {case} | {v:.3e} | {v / base['velocity_z2a']['mean']:.3f} | {acc:.3e} | "
                     f"{acc / base['acceleration']['mean']:.3f} |")
    t = summary["timing_s"]
    lines += ["", f"Run time per seed (bench simulation and the three cascades): "
              f"{', '.join(f'{x:.2f}' for x in t['simulation_per_seed'])} s; experiment total {t['total']:.1f} s.", ""]
    return "\n".join(lines)
