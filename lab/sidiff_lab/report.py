# SPDX-License-Identifier: MIT
"""Outputs of ``compare``: results.csv, results.json, report.md, the figures
(PNG) and one CSV per figure."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np

from .machine import provenance
from .rows import CostLine, NominalRatio, ProtocolRanking, Ranking, ResultRow, SpeedLine, TargetLine

__all__ = ["RESULT_COLUMNS", "FIGURES", "NOT_CONVERGED", "write_all", "rewrite", "read_results", "add_ratios",
           "ranking", "on_target_grid", "target_table", "nominal_against_constant_theta", "TARGET_FAMILIES",
           "TARGET_WHITE_M", "TARGET_NOISES"]

#: Columns of results.csv, one row per method and scenario.
RESULT_COLUMNS = (
    "protocol", "tuned_on", "method", "family", "causal", "scenario", "signal", "noise", "noise_std_m",
    "quantisation_m", "h_s", "n_samples", "window_from_s", "status", "reason", "ratio_to_best_oracle",
    "j_lag", "j_noise",
    "rms_velocity", "rms_acceleration", "sse_velocity", "sse_acceleration",
    "lag_velocity", "rms_at_lag_velocity", "lag_acceleration", "rms_at_lag_acceleration",
    "peak_velocity", "peak_acceleration", "score_train", "score_heldout", "ns_per_sample",
    "evaluations", "budget", "planned_evaluations", "j25", "j50", "j100", "converged",
    "tune_seconds", "tune_cpu_seconds", "params", "library", "timed", "notes",
)
#: Mark of a result whose tuning did not converge (in every table).
NOT_CONVERGED = "†"
#: Figure files and the CSV that holds each one's data.
FIGURES_ERROR = "error_vs_noise_h{h}.png"
FIGURES = {"accuracy_vs_cost.png": "accuracy_vs_cost.csv", FIGURES_ERROR: "error_vs_noise.csv"}
PEER_FAMILIES = ("pynumdiff", "derivative", "filterpy", "pykalman", "oneeuro")
CAUSAL_FOOTNOTE = ("causal: *yes* = the estimate after sample k uses samples 0…k only (usable in a control "
                   "loop); *no* = offline: the method sees the whole record, future samples included, so its "
                   "errors are not comparable with a real-time differentiator's.")


def _yn(b: Any) -> str:
    return "yes" if b else "no"


def _fmt(v: Any) -> str:
    if isinstance(v, bool):
        return _yn(v)
    if isinstance(v, (float, np.floating)):
        return "nan" if not math.isfinite(v) else f"{float(v):.9g}"
    if isinstance(v, dict):
        return json.dumps(v, sort_keys=True)
    return str(v)


def _g(v: Any, digits: int = 3) -> str:
    """Short number for the markdown tables."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return str(int(v))
    v = float(v)
    if v == 0:
        return "0"
    return f"{v:.{digits}g}" if 1e-3 <= abs(v) < 1e4 else f"{v:.{digits - 1}e}"


def _params(p: Optional[Dict[str, float]]) -> str:
    if not p:
        return "–"
    return ", ".join(f"{k}={_g(v)}" for k, v in p.items())


def write_all(out_dir: Path, rows: List[ResultRow], meta: Dict[str, Any]) -> None:
    """Write results.csv, results.json, the figures and their CSV, and report.md into ``out_dir``.

    Parameters
    ----------
    out_dir : pathlib.Path
        Output folder (created if missing).
    rows : list of ResultRow
        The results rows, one per protocol, method and scenario.
    meta : dict of str to object
        Settings, scenarios, methods, versions and times of the run.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    add_ratios(rows)
    _write_results_csv(out_dir / "results.csv", rows)
    (out_dir / "results.json").write_text(json.dumps({"meta": meta, "rows": [r.to_dict() for r in rows]}, indent=1,
                                                     default=_json_default) + "\n", encoding="utf-8")
    figures = _figures(out_dir, [r for r in rows if r.protocol == "oracle"])
    (out_dir / "report.md").write_text(report_markdown(rows, meta, figures), encoding="utf-8")


def rewrite(out_dir: Path) -> None:
    """Write report.md, the figures and the CSV again from ``out_dir/results.json``.

    Parameters
    ----------
    out_dir : pathlib.Path
        Output folder of an earlier run (``ValueError`` if its results.json cannot be read).
    """
    out_dir = Path(out_dir)
    try:
        data = json.loads((out_dir / "results.json").read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ValueError(f"--report-only: cannot read {out_dir / 'results.json'}: {exc}") from None
    rows = []
    for r in data["rows"]:               # a run before the once protocol: its rows are oracle rows
        r.setdefault("protocol", "oracle")
        r.setdefault("tuned_on", r["scenario"])
        r.setdefault("noise", "white")
        rows.append(ResultRow.from_dict(r))
    write_all(out_dir, rows, data["meta"])


def _json_default(o: Any) -> Any:
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.bool_):
        return bool(o)
    return str(o)


#: Columns of results.csv that read ``nan`` where the row has no value (the others read empty, but for
#: ``converged``, whose ``None`` is the tuner's "not tuned").
_NAN_WHEN_ABSENT = ("rms", "sse", "lag", "peak", "score", "ns")


def _cell(column: str, value: Any) -> str:
    if value is None and column != "converged":
        return _fmt(math.nan) if column.startswith(_NAN_WHEN_ABSENT) else ""
    return _fmt(value)


def _write_results_csv(path: Path, rows: Sequence[ResultRow]) -> None:
    with open(path, "w", encoding="utf-8", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(RESULT_COLUMNS)
        for r in rows:
            w.writerow([_cell(c, getattr(r, c)) for c in RESULT_COLUMNS])


def read_results(path: Path) -> List[Dict[str, str]]:
    """The rows of a results.csv.

    Parameters
    ----------
    path : pathlib.Path
        The CSV file.

    Returns
    -------
    list of dict of str to str
        One dictionary per row, column name to text.
    """
    with open(path, encoding="utf-8", newline="") as fh:
        return list(csv.DictReader(fh))


def _write_csv(path: Path, header: Sequence[str], rows: Iterable[Sequence[Any]]) -> None:
    with open(path, "w", encoding="utf-8", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(header)
        for r in rows:
            w.writerow([_fmt(v) for v in r])


# ---------------------------------------------------------------------------
# Aggregates
# ---------------------------------------------------------------------------

def _methods_in_order(rows: Sequence[ResultRow]) -> List[str]:
    seen: List[str] = []
    for r in rows:
        if r.method not in seen:
            seen.append(r.method)
    return seen


def _by_method(rows: Sequence[ResultRow]) -> Dict[str, List[ResultRow]]:
    out: Dict[str, List[ResultRow]] = {}
    for r in rows:
        out.setdefault(r.method, []).append(r)
    return out


def _median(values: Iterable[float]) -> float:
    v = [x for x in values if isinstance(x, (int, float)) and math.isfinite(x)]
    return float(np.median(v)) if v else math.nan


def _ok_j(r: ResultRow) -> float:
    j = r.score_heldout
    return float(j) if r.status == "ok" and isinstance(j, (int, float)) and math.isfinite(j) else math.nan


def add_ratios(rows: Sequence[ResultRow]) -> None:
    """Set ``ratio_to_best_oracle`` of every row: its held-out J over the best oracle J of any causal method.

    The best is taken per scenario over the ``oracle`` rows of causal methods with status ok; a row
    without a finite J, or a scenario without such a best, gets NaN.

    Parameters
    ----------
    rows : sequence of ResultRow
        The results rows (changed in place).
    """
    best: Dict[str, float] = {}
    for r in rows:
        j = _ok_j(r)
        if r.protocol == "oracle" and r.causal and math.isfinite(j):
            best[r.scenario] = min(best.get(r.scenario, math.inf), j)
    for r in rows:
        j, b = _ok_j(r), best.get(r.scenario, math.nan)
        r.ratio_to_best_oracle = j / b if math.isfinite(j) and math.isfinite(b) and b > 0 else math.nan


def _num(v: Optional[float]) -> float:
    """A value that may be absent, as a float (NaN for absent)."""
    return math.nan if v is None else float(v)


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _noise_free(r: ResultRow) -> bool:
    """A scenario without any noise: white of σ = 0."""
    return r.noise == "white" and float(r.noise_std_m) == 0.0


def _is_converged(r: ResultRow) -> bool:
    """False only for a tuned row whose tuning ran and did not converge."""
    return not (r.tuned and r.status == "ok" and r.converged is False)


def ranking(rows: Sequence[ResultRow]) -> List[Ranking]:
    """Per method and protocol: median and worst ratio to the best oracle J, over the scenarios with noise.

    The noise-free scenarios (white noise of σ = 0) are summarised apart (``clean_median``,
    ``clean_worst``): there the best J is a pure lag error, orders of magnitude below the
    others, so a method tuned for noise has ratios of 10–10⁴ that would hide every other
    difference. A scenario where the method failed or was skipped counts in ``missing``
    (not in the ratios).

    Parameters
    ----------
    rows : sequence of ResultRow
        The results rows, with ``ratio_to_best_oracle`` (:func:`add_ratios`).

    Returns
    -------
    list of Ranking
        One per method: its ratios per protocol, its oracle tunings, how many converged, and the gap
        (median held-out J / training J of the oracle rows).
    """
    out = []
    for name, rs in _by_method(rows).items():
        protocols: Dict[str, ProtocolRanking] = {}
        for proto in ("oracle", "once"):
            clean = [float(r.ratio_to_best_oracle) for r in rs if r.protocol == proto and _noise_free(r)
                     and math.isfinite(r.ratio_to_best_oracle)]
            pr = [r for r in rs if r.protocol == proto and not _noise_free(r)]
            ok = [r for r in pr if math.isfinite(r.ratio_to_best_oracle)]
            ratios = [float(r.ratio_to_best_oracle) for r in ok]
            worst = max(ok, key=lambda r: float(r.ratio_to_best_oracle)) if ok else None
            protocols[proto] = ProtocolRanking(
                median=float(np.median(ratios)) if ratios else math.nan,
                worst=float(worst.ratio_to_best_oracle) if worst else math.nan,
                worst_scenario=worst.scenario if worst else "", ok=len(ok), missing=len(pr) - len(ok),
                clean_median=float(np.median(clean)) if clean else math.nan,
                clean_worst=float(np.max(clean)) if clean else math.nan, lag_share=_lag_share(ok))
        tuned = [r for r in rs if r.protocol == "oracle" and r.tuned and r.status == "ok"]
        gaps = [_ok_j(r) / float(r.score_train) for r in tuned
                if math.isfinite(_ok_j(r)) and math.isfinite(r.score_train) and r.score_train > 0]
        out.append(Ranking(method=name, causal=rs[0].causal, protocols=protocols,
                           tunings=len(tuned), converged=sum(_is_converged(r) for r in tuned),
                           gap=float(np.median(gaps)) if gaps else math.nan,
                           gap_worst=float(np.max(gaps)) if gaps else math.nan,
                           skipped=sum(r.protocol == "oracle" and r.tuned and r.status == "skipped" for r in rs)))
    return out


def _lag_share(rows: Sequence[ResultRow]) -> float:
    """Median over the rows of J_lag / (J_lag + J_noise) (NaN without one)."""
    shares = [_num(r.j_lag) / (_num(r.j_lag) + _num(r.j_noise)) for r in rows
              if _finite(r.j_lag) and _finite(r.j_noise) and _num(r.j_lag) + _num(r.j_noise) > 0]
    return float(np.median(shares)) if shares else math.nan


def cost_table(rows: Sequence[ResultRow]) -> List[CostLine]:
    """Per method: median ns/sample and median held-out J over its scenarios.

    Parameters
    ----------
    rows : sequence of ResultRow
        The results rows.

    Returns
    -------
    list of CostLine
        One per method: medians and counts of ok, failed and skipped scenarios.
    """
    out = []
    for name, rs in _by_method(rows).items():
        ok = [r for r in rs if r.status == "ok"]
        out.append(CostLine(method=name, family=rs[0].family, causal=rs[0].causal,
                            median_ns_per_sample=_median(r.ns_per_sample for r in ok),
                            median_score_heldout=_median(r.score_heldout for r in ok),
                            scenarios_ok=len(ok), scenarios_failed=sum(r.status == "failed" for r in rs),
                            scenarios_skipped=sum(r.status == "skipped" for r in rs), scenarios_total=len(rs)))
    return out


def speed_ratios(rows: Sequence[ResultRow], reference: str) -> List[SpeedLine]:
    """ns/sample of every method over the reference's, scenario by scenario (median of the ratios).

    Parameters
    ----------
    rows : sequence of ResultRow
        The results rows.
    reference : str
        Name of the reference method.

    Returns
    -------
    list of SpeedLine
        One per other method: median ns/sample, median ratio, scenarios compared.
    """
    ref = {r.scenario: r.ns_per_sample for r in rows
           if r.method == reference and r.status == "ok"}
    out = []
    for name, rs in _by_method(rows).items():
        if name == reference:
            continue
        ratios = [r.ns_per_sample / ref[r.scenario] for r in rs
                  if r.status == "ok" and r.scenario in ref and math.isfinite(r.ns_per_sample)
                  and ref[r.scenario] > 0]
        out.append(SpeedLine(method=name, causal=rs[0].causal,
                             median_ns_per_sample=_median(r.ns_per_sample for r in rs if r.status == "ok"),
                             ratio=_median(ratios), scenarios=len(ratios)))
    return out


# ---------------------------------------------------------------------------
# Figures
# ---------------------------------------------------------------------------

def _figures(out_dir: Path, rows: Sequence[ResultRow]) -> List[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written: List[str] = []
    methods = _methods_in_order(rows)
    causal = {r.method: r.causal for r in rows}
    cmap = plt.get_cmap("tab20")
    colour = {m: cmap(i % 20) for i, m in enumerate(methods)}

    # Error against noise level, one figure per h.
    _write_csv(out_dir / "error_vs_noise.csv",
               ("method", "causal", "signal", "h_s", "noise_std_m", "status", "rms_velocity", "rms_acceleration"),
               [(r.method, r.causal, r.signal, r.h_s, r.noise_std_m, r.status,
                 r.rms_velocity, r.rms_acceleration) for r in rows])
    for h in sorted({r.h_s for r in rows}, reverse=True):
        hr = [r for r in rows if r.h_s == h]
        signals = list(dict.fromkeys(r.signal for r in hr))
        fig, axes = plt.subplots(len(signals), 2, figsize=(11, 2.8 * len(signals) + 1.2), squeeze=False)
        for i, sig in enumerate(signals):
            sr = [r for r in hr if r.signal == sig]
            noises = sorted({r.noise_std_m for r in sr})
            for j, (key, unit) in enumerate((("rms_velocity", "m/s"), ("rms_acceleration", "m/s²"))):
                ax = axes[i][j]
                for m in methods:
                    pts = {r.noise_std_m: getattr(r, key) for r in sr if r.method == m and r.status == "ok"}
                    ys = [pts.get(n, math.nan) for n in noises]
                    if not any(math.isfinite(y) and y > 0 for y in ys):
                        continue
                    ours = m.startswith("sidiff")
                    ax.plot(range(len(noises)), ys, "-" if causal[m] else "--", marker="o" if causal[m] else "x",
                            color=colour[m], label=m, lw=2.4 if ours else 1.1, ms=5 if ours else 3.5,
                            zorder=3 if ours else 2)
                ax.set_yscale("log")
                ax.set_xticks(range(len(noises)))
                ax.set_xticklabels([f"{n:g}" for n in noises])
                ax.set_title(f"{sig}, h = {h:g} s: RMS {key.split('_')[1]} error [{unit}]", fontsize=9)
                ax.grid(True, which="both", alpha=0.3)
                if i == len(signals) - 1:
                    ax.set_xlabel("position noise σ [m]")
        handles, labels = axes[0][0].get_legend_handles_labels()
        for ax in axes.flat:
            for hd, lb in zip(*ax.get_legend_handles_labels()):
                if lb not in labels:
                    handles.append(hd)
                    labels.append(lb)
        fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=7, frameon=False)
        fig.suptitle("Held-out RMS error against the noise level (solid: causal, dashed: offline)", fontsize=10)
        fig.tight_layout(rect=(0, 0.04 + 0.012 * math.ceil(len(labels) / 4), 1, 0.97))
        name = FIGURES_ERROR.format(h=f"{h:g}")
        fig.savefig(out_dir / name, dpi=100)
        plt.close(fig)
        written.append(name)

    # Accuracy against cost.
    table = cost_table(rows)
    _write_csv(out_dir / "accuracy_vs_cost.csv",
               ("method", "family", "causal", "median_ns_per_sample", "median_score_heldout", "scenarios_ok",
                "scenarios_failed", "scenarios_skipped", "scenarios_total"),
               [(t.method, t.family, t.causal, t.median_ns_per_sample, t.median_score_heldout,
                 t.scenarios_ok, t.scenarios_failed, t.scenarios_skipped, t.scenarios_total) for t in table])
    fig, ax = plt.subplots(figsize=(8, 5.5))
    for t in table:
        x, y = t.median_ns_per_sample, t.median_score_heldout
        if not (math.isfinite(x) and math.isfinite(y) and x > 0 and y > 0):
            continue
        c = colour[t.method]
        ax.scatter([x], [y], s=40, marker="o", facecolors=c if t.causal else "none", edgecolors=c)
        k = table.index(t)
        ax.annotate(t.method, (x, y), fontsize=7, xytext=(4, 6 - 12 * (k % 3)), textcoords="offset points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("median ns/sample (wall time of the call / samples)")
    ax.set_ylabel("median held-out J = SSE_v/var(v) + SSE_a/var(a)")
    ax.set_title("Accuracy against cost: medians over the scenarios each method ran on\n"
                 "(filled: causal, hollow: offline; see the counts in report.md)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out_dir / "accuracy_vs_cost.png", dpi=100)
    plt.close(fig)
    written.append("accuracy_vs_cost.png")
    return written



# ---------------------------------------------------------------------------
# report.md
# ---------------------------------------------------------------------------

def _best(rows: Sequence[ResultRow], pred: Callable[[ResultRow], Any]) -> Optional[ResultRow]:
    cand = [r for r in rows if pred(r) and r.status == "ok" and math.isfinite(r.score_heldout)]
    return min(cand, key=lambda r: float(r.score_heldout)) if cand else None


def _metric_row(r: ResultRow, with_params: bool = True, once: Optional[ResultRow] = None) -> str:
    status = r.status if r.status != "ok" else ""
    cells = [r.method + _mark(r), _yn(r.causal)]
    tail = [_g(r.ratio_to_best_oracle), f"{_g(r.j_lag)} / {_g(r.j_noise)}",
            (_g(once.score_heldout) + _mark(once)) if once and once.status == "ok" else
            (once.status if once else "–"),
            _g(once.ratio_to_best_oracle) if once else "–"]
    if r.status != "ok":
        reason = r.reason.replace("|", "/")
        cells += [f"**{status}**: {reason}"] + ["–"] * 12 + tail[2:]
        return "| " + " | ".join(cells) + " |"
    else:
        evals = f"{r.evaluations}/{r.budget}" if r.tuned else "–"
        cells += [_params(r.params) if with_params else "", evals,
                  _g(r.rms_velocity), _g(r.rms_acceleration),
                  _g(r.sse_velocity), _g(r.sse_acceleration),
                  f"{r.lag_velocity} ({_g(r.rms_at_lag_velocity)})",
                  f"{r.lag_acceleration} ({_g(r.rms_at_lag_acceleration)})",
                  f"{_g(r.peak_velocity)} / {_g(r.peak_acceleration)}",
                  _g(r.score_heldout), _g(r.ns_per_sample)] + tail
    return "| " + " | ".join(cells) + " |"


METRIC_HEADER = ("| method | causal | tuned parameters | evals | RMS v [m/s] | RMS a [m/s²] | SSE v | SSE a "
                 "| lag v (RMS at lag) | lag a (RMS at lag) | peak v / a | J held-out | ns/sample | ratio "
                 "| J lag / J noise | J once | ratio once |\n"
                 "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")


def report_markdown(rows: Sequence[ResultRow], meta: Dict[str, Any], figures: Sequence[str]) -> str:
    """The text of report.md.

    Parameters
    ----------
    rows : sequence of ResultRow
        The results rows (both protocols).
    meta : dict of str to object
        Settings, scenarios, methods, versions and times of the run.
    figures : sequence of str
        File names of the figures written.

    Returns
    -------
    str
        The markdown report.
    """
    st = meta["settings"]
    bud = st["budget"]
    sec = meta["seconds"]
    orc = [r for r in rows if r.protocol == "oracle"]
    protocols = list(dict.fromkeys(r.protocol for r in rows))
    rule = bud.get("rule") or (f"fixed: population {bud.get('population')} × {bud.get('generations')} generations")
    L: List[str] = ["# Comparison lab: sidiff against baselines and peer libraries", ""]
    L += provenance(meta["command"], sec["total"], meta["machine"],
                    f"tuning and scoring {sec['tuning_and_scoring']:.1f} s on {st['jobs']} worker(s), executor "
                    f"{st.get('executor', 'process')}, timing {sec['timing']:.1f} s alone")
    L += [f"Mode: {'quick (reduced grid)' if st['quick'] else 'full'}; {len(meta['scenarios'])} scenarios, "
          f"{len(meta['methods'])} methods, protocols {', '.join(protocols)}, {len(rows)} rows.", "",
          f"Seeds: training {st['train_seeds']}, held-out {st['heldout_seeds']}. Optimiser: scipy "
          f"differential_evolution, seed {bud['seed']}, the same for every method; budget {rule}. Search in "
          f"log10 where marked (log10(1 − x) for θ-like parameters), initial population a seeded Latin "
          f"hypercube whose first member is the method's default; a method whose estimated tuning time exceeds "
          f"{bud['max_seconds']:g} CPU s ({st.get('nominal_time_factor', 1):g}× that on the nominal scenarios, whose "
          f"tuning serves both protocols) is skipped on that scenario (reported). Objective on the training seeds "
          f"and score on the held-out seeds: J = SSE_v/var(v) + SSE_a/var(a) over the metrics window "
          f"(variances of the true derivatives; 2 ≈ as bad as the mean). A tuning has converged when the last "
          f"half of its evaluations improved its best training J by less than 2 %; {NOT_CONVERGED} marks every "
          f"result whose tuning did not.", ""]
    if meta.get("nominal"):
        L += ["Protocols: **oracle** = each method tuned on the scenario it is scored on; **once** = each method "
              "tuned once per sampling period on the nominal scenario ("
              + ", ".join(f"h = {h} s: `{n}`" for h, n in meta["nominal"].items())
              + ") and scored unchanged on every scenario at that h. Ratio = held-out J / the best oracle "
              "held-out J of any causal method on that scenario (1 = as good as the best method tuned for it).",
              ""]
    L += ["## Availability", ""]
    if meta["absent"]:
        for note in meta["absent"]:
            L.append(f"- {note}")
    else:
        L.append("- every package was available")
    if meta["versions"]:
        L.append("- versions: " + ", ".join(f"{k} {v}" for k, v in meta["versions"].items()))
    L.append("")

    L += _summary_section(rows)
    L += _targets_section(rows)
    L += _ranking_section(rows)
    L += _conditions_section(rows)
    L += _convergence_section(rows)
    L += _headline(orc, meta)
    L += _methods_section(meta)
    L += _noise_summary([r for r in orc if r.noise == "white"])
    L += _cost_section(orc, figures)
    L += _speed_section(orc)
    L += _failures(orc)
    once = {(r.scenario, r.method): r for r in rows if r.protocol == "once"}
    L += ["## Per scenario", "",
          "Held-out metrics (mean over the held-out seeds) in the window, oracle protocol; the last columns "
          "give the once protocol's J and both ratios. " + CAUSAL_FOOTNOTE, ""]
    for sc in meta["scenarios"]:
        sr = [r for r in orc if r.scenario == sc["name"]]
        if not sr:
            continue
        label = sc.get("label") or (f"{sc['family']}, h = {sc['h_s']:g} s, σ = {sc['noise_std_m']:g} m"
                                    + (f", quantisation {sc['quantisation_m']:g} m" if sc["quantisation_m"] else "")
                                    + f", {sc['duration_s']:g} s")
        L += [f"### {sc['name']}", "", f"{label}, window t ≥ {sc['steady_from_s']:g} s", "", METRIC_HEADER]
        L += [_metric_row(r, once=once.get((r.scenario, r.method))) for r in sr]
        L.append("")
    L += _definitions(meta)
    return "\n".join(L) + "\n"


def _mark(r: Optional[ResultRow]) -> str:
    return "" if r is None or _is_converged(r) else NOT_CONVERGED


def _ranking_section(rows: Sequence[ResultRow]) -> List[str]:
    rk = ranking(rows)
    protos = [p for p in ("oracle", "once") if any(r.protocol == p for r in rows)]
    L = ["## Ranking: ratio to the best oracle-tuned causal method", "",
         "Per method, over every scenario with noise it ran on: the median and the worst ratio of its held-out "
         "J to the best oracle J of any causal method on that scenario. Causal methods first, by their worst "
         "ratio under the last protocol; missing = failed or skipped scenarios (not in the ratios). The "
         "noise-free scenarios (σ = 0) are in their own columns: there the best J is a pure lag error, orders "
         "of magnitude below the others, and the ratios of a method tuned for noise would hide the rest. "
         "Lag share = median over the scenarios with noise of J_lag / (J_lag + J_noise), where J_lag is the "
         "J of the same estimator on the noise-free samples of the same run (its dynamics: lag and bias) and "
         "J_noise the J of what the noise adds (synthetic signals only): near 1 the method is too slow for "
         "the signal, near 0 it lets too much noise through. "
         "Converged = oracle tunings that converged / tunings; gap = median (worst) held-out J / training J "
         "of the oracle tunings (above 1: the tuning fitted its training seeds better than it generalises).", ""]
    head = "| method | causal | " + " | ".join(f"{p} median | {p} worst (scenario) | {p} missing" for p in protos)
    head += " | " + " | ".join(f"{p} σ = 0 median (worst)" for p in protos)
    head += " | " + " | ".join(f"{p} lag share" for p in protos)
    L += [head + " | converged | gap |",
          "|---|---|" + "---|---|---|" * len(protos) + "---|" * (2 * len(protos)) + "---|---|"]
    last = protos[-1] if protos else "oracle"
    rk.sort(key=lambda d: (not d.causal, d.protocols[last].worst if math.isfinite(d.protocols[last].worst)
                           else math.inf))
    for d in rk:
        mark = NOT_CONVERGED if d.converged < d.tunings else ""
        cells = []
        for p in protos:
            q = d.protocols[p]
            cells += [_g(q.median), f"{_g(q.worst)} ({q.worst_scenario or '–'})", str(q.missing)]
        cells += [f"{_g(d.protocols[p].clean_median)} ({_g(d.protocols[p].clean_worst)})" for p in protos]
        cells += [_g(d.protocols[p].lag_share, 2) for p in protos]
        L.append(f"| {d.method}{mark} | {_yn(d.causal)} | " + " | ".join(cells)
                 + f" | {d.tunings_text()} | {_g(d.gap)} ({_g(d.gap_worst)}) |")
    L.append("")
    return L


def _summary_section(rows: Sequence[ResultRow], signal: str = "sines") -> List[str]:
    """The two tables of docs/results.md ("The comparison lab"): the causal methods' ranking, and tune-once
    on one signal across its noise (at h = 0.02 s, else the longest h run)."""
    rk = [d for d in ranking(rows) if d.causal]
    hs = {r.h_s for r in rows if r.protocol == "once" and r.signal == signal}
    if not rk or not hs:
        return []
    h = 0.02 if 0.02 in hs else max(hs)
    rk.sort(key=lambda d: d.protocols["once"].median if math.isfinite(d.protocols["once"].median) else math.inf)
    L = ["## Summary", "",
         "Causal methods, over the scenarios with noise (σ = 0 apart: there the best J is a pure lag error); "
         "ratio = held-out J / the best oracle J of any causal method on that scenario; lag share as in the "
         "ranking below; tunings converged = oracle tunings that converged / tunings.", "",
         "| method | oracle: median / worst ratio | tune once: median / worst ratio | tune once, σ = 0: median "
         "| lag share (once) | tunings converged |", "|---|---|---|---|---|---|"]
    for d in rk:
        orc, once = d.protocols["oracle"], d.protocols["once"]
        L.append(f"| {d.method} | {_g(orc.median)} / {_g(orc.worst)} | {_g(once.median)} / "
                 f"{_g(once.worst)} | {_g(once.clean_median)} | {_g(once.lag_share, 2)} | {d.tunings_text()} |")
    sr = [r for r in rows if r.protocol == "once" and r.signal == signal and r.h_s == h
          and not _noise_free(r)]
    if sr:
        conds = list(dict.fromkeys(_condition(r) for r in sorted(
            sr, key=lambda r: (r.noise != "white", float(r.noise_std_m)))))
        nominal_cond = next((_condition(r) for r in sr if r.scenario == r.tuned_on), "")
        L += ["", f"Tuned once on the nominal scenario and scored on the other noise of the same signal ({signal}, "
              f"h = {h:g} s): ratio to the best oracle-tuned causal method of each column.", "",
              "| method | " + " | ".join(c + (" (nominal)" if c == nominal_cond else "") for c in conds)
              + " | worst |", "|---|" + "---|" * (len(conds) + 1)]
        for d in rk:
            cells, vals = [], []
            for c in conds:
                r = next((x for x in sr if x.method == d.method and _condition(x) == c), None)
                v = float(r.ratio_to_best_oracle) if r is not None else math.nan
                cells.append(_g(v) + _mark(r) if math.isfinite(v) else "–")
                if math.isfinite(v):
                    vals.append(v)
            L.append(f"| {d.method} | " + " | ".join(cells) + f" | {_g(max(vals)) if vals else '–'} |")
    L.append("")
    return L


#: The grid of the adaptation's targets: every synthetic family at three white-noise levels, and the sines
#: with switching, ramp and outlier noise, at every h of the run.
TARGET_FAMILIES = ("sines", "chirp", "accel_steps", "stickslip")
TARGET_WHITE_M = (1e-5, 1e-4, 1e-3)
TARGET_NOISES = ("switching", "ramp", "outliers")


def on_target_grid(r: ResultRow) -> bool:
    """A row of the adaptation's target grid (:data:`TARGET_FAMILIES` × :data:`TARGET_WHITE_M`, and the sines
    with :data:`TARGET_NOISES`).

    Parameters
    ----------
    r : ResultRow
        A results row.

    Returns
    -------
    bool
        Whether its scenario is on the grid.
    """
    if r.signal not in TARGET_FAMILIES:
        return False
    noise = r.noise
    if noise == "white":
        return any(math.isclose(float(r.noise_std_m), s) for s in TARGET_WHITE_M)
    return r.signal == "sines" and noise in TARGET_NOISES


def target_table(rows: Sequence[ResultRow]) -> List[TargetLine]:
    """Per causal method, tune-once ratios over the target grid (:func:`on_target_grid`).

    Parameters
    ----------
    rows : sequence of ResultRow
        The results rows; those of the once protocol count, with their ``ratio_to_best_oracle``.

    Returns
    -------
    list of TargetLine
        One per causal method with a ratio there, sorted by median.
    """
    out = []
    hs = sorted({float(r.h_s) for r in rows if on_target_grid(r)}, reverse=True)
    for name, rs in _by_method(rows).items():
        mine = [r for r in rs if r.protocol == "once" and r.causal and on_target_grid(r)]
        if not mine:
            continue
        ok = [r for r in mine if math.isfinite(r.ratio_to_best_oracle)]
        if not ok:
            continue
        worst = max(ok, key=lambda r: float(r.ratio_to_best_oracle))
        by_h: Dict[float, Tuple[float, float]] = {}
        for h in hs:
            q = [float(r.ratio_to_best_oracle) for r in ok if float(r.h_s) == h]
            by_h[h] = (_median(q), max(q) if q else math.nan)
        out.append(TargetLine(method=name, n=len(ok), missing=len(mine) - len(ok),
                              median=_median(float(r.ratio_to_best_oracle) for r in ok),
                              worst=float(worst.ratio_to_best_oracle), worst_scenario=worst.scenario,
                              lag_share=_lag_share(ok), converged=all(_is_converged(r) for r in mine), by_h=by_h))
    out.sort(key=lambda d: d.median if math.isfinite(d.median) else math.inf)
    return out


def nominal_against_constant_theta(rows: Sequence[ResultRow], constant: str = "sidiff-case1"
                                   ) -> List[NominalRatio]:
    """At each h's nominal scenario, every causal method's held-out J over the constant-θ cascade's, both tuned
    there (the once protocol's nominal rows).

    Parameters
    ----------
    rows : sequence of ResultRow
        The results rows.
    constant : str
        The constant-θ cascade's method name.

    Returns
    -------
    list of NominalRatio
        One per causal method and nominal scenario.
    """
    nominal = [r for r in rows if r.protocol == "once" and r.causal and r.scenario == r.tuned_on]
    ref = {r.scenario: _ok_j(r) for r in nominal if r.method == constant}
    out = []
    for r in nominal:
        b, j = ref.get(r.scenario, math.nan), _ok_j(r)
        if math.isfinite(b) and b > 0 and math.isfinite(j):
            out.append(NominalRatio(method=r.method, h_s=float(r.h_s), scenario=r.scenario, ratio=j / b))
    return out


def _targets_section(rows: Sequence[ResultRow]) -> List[str]:
    tt = target_table(rows)
    if not tt:
        return []
    hs = list(tt[0].by_h)
    L = ["## Tune once on the adaptation's target grid", "",
         "Every synthetic family (" + ", ".join(TARGET_FAMILIES) + ") at σ = "
         + ", ".join(f"{s:g}" for s in TARGET_WHITE_M) + " m and the sines with "
         + ", ".join(TARGET_NOISES) + " noise, at every h; once protocol (tuned on the nominal scenario of each h, "
         "or not tuned); ratio = held-out J / the best oracle-tuned causal method of the scenario; lag share as "
         "in the ranking. Causal methods, by median.", "",
         "| method | scenarios | median | worst (scenario) | " + " | ".join(f"h = {h:g} s: median / worst" for h in hs)
         + " | lag share |", "|---|---|---|---|" + "---|" * len(hs) + "---|"]
    for d in tt:
        mark = "" if d.converged else NOT_CONVERGED
        cells = [f"{_g(d.by_h[h][0])} / {_g(d.by_h[h][1])}" for h in hs]
        L.append(f"| {d.method}{mark} | {d.n}" + (f" ({d.missing} missing)" if d.missing else "")
                 + f" | {_g(d.median)} | {_g(d.worst)} ({d.worst_scenario}) | " + " | ".join(cells)
                 + f" | {_g(d.lag_share, 2)} |")
    nom = nominal_against_constant_theta(rows)
    sid = [n for n in nom if n.method.startswith("sidiff-")]
    if sid:
        nh = sorted({n.h_s for n in sid}, reverse=True)
        names = list(dict.fromkeys(n.method for n in sid))
        L += ["", "At the nominal scenario of each h: held-out J / that of the constant-θ cascade "
              "(`sidiff-case1`), both tuned there.", "",
              "| method | " + " | ".join(f"h = {h:g} s" for h in nh) + " |", "|---|" + "---|" * len(nh)]
        for m in names:
            cells = [next((_g(n.ratio) for n in sid if n.method == m and n.h_s == h), "–") for h in nh]
            L.append(f"| {m} | " + " | ".join(cells) + " |")
    L.append("")
    return L


def _condition(r: ResultRow) -> str:
    kind = r.noise
    if kind == "white":
        return f"σ {float(r.noise_std_m):g}"
    return str(kind)


def _conditions_section(rows: Sequence[ResultRow]) -> List[str]:
    """Worst ratio per method and noise condition, per protocol and h."""
    L: List[str] = []
    methods = _methods_in_order(rows)
    causal = {r.method: r.causal for r in rows}
    for proto in ("once", "oracle"):
        pr = [r for r in rows if r.protocol == proto]
        if not pr:
            continue
        L += [f"## {proto}: worst ratio per noise condition", "",
              "Worst ratio over the signal families (bench, sines, chirp, accel_steps, stickslip) with that "
              "noise, per sampling period; – = not run or failed everywhere.", ""]
        for h in sorted({r.h_s for r in pr}, reverse=True):
            hr = [r for r in pr if r.h_s == h]
            conds = list(dict.fromkeys(_condition(r) for r in sorted(hr, key=lambda r: (r.noise != "white",
                                                                                      float(r.noise_std_m)))))
            L += [f"### {proto}, h = {h:g} s", "",
                  "| method | causal | " + " | ".join(conds) + " | worst |", "|---|---|" + "---|" * (len(conds) + 1)]
            for m in methods:
                cells, allr = [], []
                for c in conds:
                    rs = [r for r in hr if r.method == m and _condition(r) == c
                          and math.isfinite(r.ratio_to_best_oracle)]
                    if not rs:
                        cells.append("–")
                        continue
                    w = max(rs, key=lambda r: float(r.ratio_to_best_oracle))
                    allr.append(float(w.ratio_to_best_oracle))
                    cells.append(_g(w.ratio_to_best_oracle) + _mark(w))
                L.append(f"| {m} | {_yn(causal[m])} | " + " | ".join(cells) + f" | {_g(max(allr)) if allr else '–'} |")
            L.append("")
    return L


def _convergence_section(rows: Sequence[ResultRow]) -> List[str]:
    tuned = [r for r in rows if r.protocol == "oracle" and r.tuned and r.status == "ok"]
    L = ["## Convergence of the tunings", "",
         "Per method, over its oracle tunings: evaluations spent (planned), the median over the scenarios of "
         "J_25% / J_100% and J_50% / J_100% (best training J after 25 % and 50 % of the evaluations, over "
         "the final best), and how many converged (J_50% − J_100% ≤ 2 % of J_50%).", "",
         "| method | tunings | evaluations (planned) | median J25/J100 | median J50/J100 | worst J50/J100 | converged |",
         "|---|---|---|---|---|---|---|"]
    for name, rs in _by_method(tuned).items():
        def ratio(r: ResultRow, key: str) -> float:
            a, b = getattr(r, key), r.j100
            return float(a) / float(b) if isinstance(a, (int, float)) and isinstance(b, (int, float)) \
                and math.isfinite(a) and math.isfinite(b) and b > 0 else math.nan
        ev = [int(r.evaluations or 0) for r in rs]
        pl = [int(r.planned_evaluations or 0) for r in rs]
        r50 = [ratio(r, "j50") for r in rs]
        conv = sum(_is_converged(r) for r in rs)
        L.append(f"| {name}{NOT_CONVERGED if conv < len(rs) else ''} | {len(rs)} | {min(ev)}–{max(ev)} "
                 f"({min(pl)}–{max(pl)}) | {_g(_median(ratio(r, 'j25') for r in rs))} | {_g(_median(r50))} | "
                 f"{_g(max((x for x in r50 if math.isfinite(x)), default=math.nan))} | {conv}/{len(rs)} |")
    L.append("")
    bad = [r for r in tuned if not _is_converged(r)]
    if bad:
        L += ["Tunings that did not converge:", "", "| method | scenario | evaluations | J25 | J50 | J100 |",
              "|---|---|---|---|---|---|"]
        for r in bad:
            L.append(f"| {r.method} | {r.scenario} | {r.evaluations} | {_g(r.j25)} | "
                     f"{_g(r.j50)} | {_g(r.j100)} |")
        L.append("")
    else:
        L += ["Every tuning converged.", ""]
    return L


def _headline(rows: Sequence[ResultRow], meta: Dict[str, Any]) -> List[str]:
    bench = [s for s in meta["scenarios"] if s["family"] == "bench"]
    if not bench:
        return []
    sc = bench[0]["name"]
    sr = [r for r in rows if r.scenario == sc]
    picks: List[Tuple[str, Optional[ResultRow]]] = []
    for name in ("sidiff-case1", "sidiff-case2", "sidiff-paper-case1", "sidiff-paper-case2"):
        picks.append((name, next((r for r in sr if r.method == name), None)))
    picks.append(("best baseline", _best(sr, lambda r: r.family == "baseline")))
    picks.append(("best causal peer", _best(sr, lambda r: r.family in PEER_FAMILIES and r.causal)))
    picks.append(("best offline peer", _best(sr, lambda r: r.family in PEER_FAMILIES and not r.causal)))
    L = ["## Headline: the bench with the paper's settings", "",
         f"Scenario `{sc}` (true plant states as the truth; their acceleration carries stick-slip and control "
         "jitter that no 5 Hz estimate follows, so every acceleration error is large against it and its best lag "
         "says little). Best = lowest held-out J.", "",
         "| pick | method | causal | RMS v [m/s] | RMS a [m/s²] | lag v | lag a | J held-out | ns/sample |",
         "|---|---|---|---|---|---|---|---|---|"]
    for label, r in picks:
        if r is None:
            L.append(f"| {label} | (not run) | | | | | | | |")
        elif r.status != "ok":
            L.append(f"| {label} | {r.method} | {_yn(r.causal)} | {r.status} | | | | | |")
        else:
            L.append(f"| {label} | {r.method} | {_yn(r.causal)} | {_g(r.rms_velocity)} | "
                     f"{_g(r.rms_acceleration)} | {r.lag_velocity} | {r.lag_acceleration} | "
                     f"{_g(r.score_heldout)} | {_g(r.ns_per_sample)} |")
    L.append("")
    ref = next((r for r in sr if r.method == "sidiff-case2" and r.status == "ok"), None)
    if ref is not None and math.isfinite(ref.ns_per_sample):
        causal = [r for r in sr if r.causal and r.family != "sidiff" and r.status == "ok"
                  and math.isfinite(r.ns_per_sample)]
        offline = [r for r in sr if not r.causal and r.status == "ok"
                   and math.isfinite(r.ns_per_sample)]
        L.append(f"Speed on this scenario: sidiff-case2 {_g(ref.ns_per_sample)} ns/sample; the others' "
                 "ns/sample over it (above 1: sidiff is faster): causal "
                 + (", ".join(f"{r.method} {_g(r.ns_per_sample / ref.ns_per_sample)}" for r in causal)
                    or "none")
                 + "; offline, for context: "
                 + (", ".join(f"{r.method} {_g(r.ns_per_sample / ref.ns_per_sample)}" for r in offline)
                    or "none") + ".")
        L.append("")
    return L


def _heading(title: str, text: str) -> List[str]:
    """A section's title and its opening paragraph."""
    return [f"## {title}", "", text, ""]


def _methods_section(meta: Dict[str, Any]) -> List[str]:
    L = _heading("Methods", "Parameters and bounds at h = 0.2 s (some bounds depend on h).") + [
         "| method | family | causal | library | timed | tuned parameters [bounds] | note |",
         "|---|---|---|---|---|---|---|"]
    for m in meta["methods"]:
        space = ", ".join(f"{p['name']} [{_g(p['low'])}, {_g(p['high'])}{', log' if p['log'] else ''}"
                          f"{', log(1−x)' if p.get('log1m') else ''}{', int' if p['integer'] else ''}]"
                          for p in m["space"]) or "none (not tuned)"
        L.append(f"| {m['name']} | {m['family']} | {_yn(m['causal'])} | {m['library']} | {m['timed']} | {space} "
                 f"| {m['note']} |")
    L += ["", CAUSAL_FOOTNOTE, ""]
    return L


_NOISE_INTRO = ("Held-out RMS velocity error [m/s] / RMS acceleration error [m/s²] per method; in bold the causal "
                "method with the lowest held-out J in that column. Figures: `error_vs_noise_h*.png`, data "
                "`error_vs_noise.csv`.")


def _noise_summary(rows: Sequence[ResultRow]) -> List[str]:
    L = _heading("Error against noise level", _NOISE_INTRO)
    methods = _methods_in_order(rows)
    causal = {r.method: r.causal for r in rows}
    for sig in dict.fromkeys(r.signal for r in rows):
        for h in sorted({r.h_s for r in rows if r.signal == sig}, reverse=True):
            sr = [r for r in rows if r.signal == sig and r.h_s == h]
            noises = sorted({r.noise_std_m for r in sr})
            L += [f"### {sig}, h = {h:g} s", "",
                  "| method | causal | " + " | ".join(f"σ = {n:g} m" for n in noises) + " |",
                  "|---|---|" + "---|" * len(noises)]
            best = {n: _best([x for x in sr if x.noise_std_m == n], lambda x: x.causal) for n in noises}
            for m in methods:
                cells = []
                for n in noises:
                    r = next((x for x in sr if x.method == m and x.noise_std_m == n), None)
                    if r is None:
                        cells.append("")
                    elif r.status != "ok":
                        cells.append(r.status)
                    else:
                        cell = f"{_g(r.rms_velocity)} / {_g(r.rms_acceleration)}"
                        cells.append(f"**{cell}**" if best[n] is r else cell)
                L.append(f"| {m} | {_yn(causal[m])} | " + " | ".join(cells) + " |")
            L.append("")
    return L


def _cost_section(rows: Sequence[ResultRow], figures: Sequence[str]) -> List[str]:
    L = _heading("Accuracy against cost",
                 "Medians over the scenarios where the method ran (`accuracy_vs_cost.png`, data "
                 "`accuracy_vs_cost.csv`). ns/sample is the wall time of one call on the held-out run divided by its "
                 "length (median of up to a few calls; for sidiff and the baselines the C++ `process` call, including "
                 "the Python binding's fixed cost per call, which matters on runs of 1000–2000 samples).") + [
         "| method | causal | median ns/sample | median J held-out | ok / failed / skipped |",
         "|---|---|---|---|---|"]
    for t in sorted(cost_table(rows), key=lambda t: (not t.causal, t.median_score_heldout
                                                    if math.isfinite(t.median_score_heldout) else math.inf)):
        L.append(f"| {t.method} | {_yn(t.causal)} | {_g(t.median_ns_per_sample)} | "
                 f"{_g(t.median_score_heldout)} | {t.scenarios_ok} / {t.scenarios_failed} / "
                 f"{t.scenarios_skipped} |")
    L.append("")
    return L


def _speed_section(rows: Sequence[ResultRow]) -> List[str]:
    L = _heading("Speed of the sidiff C++ cascade against the others",
                 "Ratio = ns/sample of the method / ns/sample of the sidiff cascade on the same scenario, median over "
                 "the scenarios (above 1: sidiff is faster). Causal methods first; the offline methods are listed "
                 "for context only (they do a different job: they smooth a whole record).")
    names = {r.method for r in rows}
    refs = [n for n in ("sidiff-case2", "sidiff-case1") if n in names]
    if not refs:
        return L + ["(sidiff was not run)", ""]
    tables = {ref: {t.method: t for t in speed_ratios(rows, ref)} for ref in refs}
    ref_ns = {ref: _median(r.ns_per_sample for r in rows if r.method == ref and r.status == "ok")
              for ref in refs}
    L.append("sidiff medians: " + ", ".join(f"{ref} {_g(ref_ns[ref])} ns/sample" for ref in refs) + ".")
    L.append("")
    L += ["| method | causal | median ns/sample | " + " | ".join(f"ratio to {ref}" for ref in refs) + " |",
          "|---|---|---|" + "---|" * len(refs)]
    others = [m for m in _methods_in_order(rows) if m not in refs]
    others.sort(key=lambda m: not next(r.causal for r in rows if r.method == m))
    for m in others:
        t0 = next((tables[ref][m] for ref in refs if m in tables[ref]), None)
        if t0 is None:
            continue
        cells = [_g(tables[ref][m].ratio) if m in tables[ref] else "–" for ref in refs]
        L.append(f"| {m} | {_yn(t0.causal)} | {_g(t0.median_ns_per_sample)} | " + " | ".join(cells) + " |")
    L.append("")
    return L


def _failures(rows: Sequence[ResultRow]) -> List[str]:
    """Failed and skipped rows grouped by method and reason; tunings cut short by the time limit."""
    import re
    bad = [r for r in rows if r.status != "ok"]
    L = ["## Failed, skipped and cut short", ""]
    if not bad:
        L += ["Every method ran on every scenario and gave finite estimates.", ""]
    else:
        L += ["| method | status | reason | scenarios |", "|---|---|---|---|"]
        groups: Dict[Tuple[str, str, str], List[ResultRow]] = {}
        for r in bad:
            reason = r.reason
            key_reason = re.sub(r"\d+(\.\d+)?", "#", reason) if r.status == "skipped" else reason
            groups.setdefault((r.method, r.status, key_reason), []).append(r)
        for (method, status, key_reason), rs in groups.items():
            if status == "skipped" and len(rs) > 1:
                # The probe's time when the skip came from it, else the mean cost of the evaluations spent.
                each = [re.search(r"\(([0-9.e+-]+) CPU s each", str(r.reason)) for r in rs]
                secs = [float(e.group(1)) if e else _num(r.probe_seconds) for e, r in zip(each, rs)]
                span = _g(min(secs)) if _g(min(secs)) == _g(max(secs)) else f"{_g(min(secs))}–{_g(max(secs))}"
                if "the plan would take" in key_reason:
                    reason = (f"after a tenth of the plan, {span} CPU s per evaluation on average: the "
                              f"{rs[0].budget} planned would exceed the time limit per tuning")
                elif "hard limit ran out" in key_reason:
                    reason = "past the plan, the hard time limit ran out before the tuning converged"
                elif "interrupted" in key_reason:
                    reason = "an evaluation was interrupted on wall time (a hard stop)"
                elif "was spent" in key_reason:
                    reason = (f"the time limit per tuning was spent before the {rs[0].budget} planned "
                              f"evaluations ({span} CPU s each on average)")
                else:
                    least = " about" if "about" in key_reason else ""
                    reason = (f"one evaluation takes{least} {span} CPU s: {rs[0].budget} would exceed the "
                              "time limit per tuning")
            elif status == "skipped":
                reason = rs[0].reason
            else:
                reason = key_reason
            names = [r.scenario for r in rs]
            where = f"all {len(names)}" if len(names) == len({x.scenario for x in rows}) \
                else f"{len(names)}: " + ", ".join(names)
            L.append(f"| {method} | {status} | {reason.replace('|', '/')} | {where} |")
        L.append("")
        if any(r.status == "skipped" for r in bad):
            L += ["Skipped = the same budget would not fit the time limit per tuning, counted in CPU seconds "
                  "(of the tuning process and of the peer worker it waits on), so that the machine's load does "
                  "not decide it (\"about\": extrapolated from the times on the first 128 and 256 samples, "
                  "before any full evaluation); `--max-tune-seconds S` raises the limit, at the per-evaluation "
                  "times above. A time limit only ever stops a tuning (and the row says so): the rows of the "
                  "tunings it did not stop depend on evaluation counts, seeds and the inputs alone.", ""]
    cut = [r for r in rows if r.status == "ok" and r.tuned and (r.evaluations or 0) < r.budget]
    if cut:
        L += ["Tunings that used fewer evaluations than the budget (differential evolution converged: the whole "
              "population scored the same):", "",
              "| method | scenarios | evaluations used (min–max of the budget) |", "|---|---|---|"]
        for name in _methods_in_order(cut):
            rs = [r for r in cut if r.method == name]
            ev = [r.evaluations or 0 for r in rs]
            L.append(f"| {name} | {len(rs)} | {min(ev)}–{max(ev)} of {rs[0].budget} |")
        L.append("")
    return L


def _definitions(meta: Dict[str, Any]) -> List[str]:
    return ["## Definitions", "",
            "- Time convention: the estimate after sample k (measured at t_k = k h) is compared with the truth "
            "at t_{k+1} (spec §3). Offline methods estimate at the sample times; their value at t_{k+1} is "
            "their estimate at index k+1 (the last one extrapolated).",
            "- Window: synthetic runs from 10 % of the run on, the bench from t = 20 s on (the paper's).",
            "- SSE = (1/n) Σ e² (the paper's index: the mean, not the sum), RMS = √SSE, peak = max |e|, over the "
            "window, pooled over the held-out seeds (mean SSE, max peak).",
            f"- Lag: the shift L in −{meta['max_lag']}…+{meta['max_lag']} samples minimising the SSE of "
            "est[k] − truth[k − L] (positive: the estimate comes L samples late), with the RMS at that lag.",
            "- J = SSE_v/var(v) + SSE_a/var(a), the variances of the true derivatives over the window of the "
            "same run: scale-free, used for tuning (training seeds) and scoring (held-out seeds).",
            "- Ratio: held-out J / the best oracle held-out J of any causal method on that scenario. "
            "J_lag / J_noise: the J of the estimator on the noise-free samples of the same run, and of what the "
            "noise adds to it (synthetic signals).",
            "- Converged: the last half of a tuning's evaluations improved its best training J by less than 2 % "
            "(after at least ten generations); † marks a result whose tuning did not.",
            "- " + CAUSAL_FOOTNOTE, ""]
