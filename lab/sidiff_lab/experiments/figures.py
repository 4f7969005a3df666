# SPDX-License-Identifier: MIT
"""Figures 4–12 of the paper, redrawn from the simulated bench (PNG)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any, Dict, List, Sequence, Tuple, Union

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import numpy.typing as npt  # noqa: E402

if TYPE_CHECKING:
    from matplotlib.figure import Figure  # Any here: Debian's matplotlib has no type information

    from ..plant import BenchRun, SampledRun
    from . import CaseResult

__all__ = ["FIGURES", "FIGURE_FILES", "captions", "paper_figures"]

#: Each figure's file and its caption (summary.md lists them).
FIGURES: Tuple[Tuple[str, str], ...] = (
    ("fig04_position.png", "Fig. 4: the reference position y_ref, the measured position (1 kHz) and its samples at "
                           "h, in m, against time in s."),
    ("fig05_normalised_sse.png", "Fig. 5: the SSE of Case 2 (θ adaptive), of the scaled preset and of the "
                                 "robust preset, the untuned kalman_bank (its one velocity in both velocity "
                                 "groups), over Case 1's (θ constant, = 1), on a log scale, for the velocity "
                                 "z2_a and z1_b and the acceleration z2_b, against the reference derivatives "
                                 "(left) and the true states (right); each bar carries its value."),
    ("fig06_velocity_constant.png", "Fig. 6: the velocity estimates z2_a and z1_b of Case 1, in m/s, with the "
                                    "reference derivative and the true velocity (1 s average)."),
    ("fig07_acceleration_constant.png", "Fig. 7: the acceleration estimate z2_b of Case 1, in m/s², with the "
                                        "reference derivative and the true acceleration (1 s average)."),
    ("fig08_velocity_adaptive.png", "Fig. 8: as Fig. 6, for Case 2 (θ adaptive)."),
    ("fig09_acceleration_adaptive.png", "Fig. 9: as Fig. 7, for Case 2 (θ adaptive)."),
    ("fig10_highpass.png", "Fig. 10: the high-pass outputs of Case 2, hp^a (of the position, m) and hp^b (of the "
                           "velocity, m/s)."),
    ("fig11_lowpass.png", "Fig. 11: the low-pass outputs r of Case 2, r^a (m) and r^b (m/s): the noise levels "
                          "that drive θ."),
    ("fig12_theta.png", "Fig. 12: θ^a and θ^b of Case 2 (dimensionless, in [0, θ_max])."),
)
FIGURE_FILES = tuple(name for name, _ in FIGURES)


def captions() -> str:
    """The figures' section of summary.md: one line per file, its caption.

    Returns
    -------
    str
        Markdown, ending with a newline.
    """
    return "\n".join(["## Figures", ""] + [f"- `{name}`: {text}" for name, text in FIGURES]) + "\n"


def _save(fig: Figure, path: Path, rect: Tuple[float, float, float, float] = (0.0, 0.0, 1.0, 1.0)) -> None:
    fig.tight_layout(rect=rect)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _time_plot_done(fig: Figure, ax: Any, path: Path, ylabel: str, title: str) -> None:
    """A plot against time finished and saved: its labels, a grid, and the legend to the right of the axes,
    where it hides no curve (tight_layout makes room for it)."""
    ax.set_xlabel("time (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    _save(fig, path)


def _smoothed(run: BenchRun, x: npt.NDArray[np.float64], t: npt.NDArray[np.float64],
              window_s: float = 1.0) -> npt.NDArray[np.float64]:
    """x of the 1 kHz log averaged over a centred window, at times t."""
    n = max(1, int(round(window_s / run.period_s)))
    avg = np.convolve(x, np.ones(n) / n, mode="same")
    return np.interp(t, run.t, avg)


def _estimate_plot(path: Path, t: npt.NDArray[np.float64], est_list: Sequence[Tuple[str, npt.NDArray[np.float64]]],
                   ref: npt.NDArray[np.float64], truth: npt.NDArray[np.float64], ylabel: str, title: str) -> None:
    fig, ax = plt.subplots(figsize=(9.6, 3.6))
    ax.plot(t, truth, color="0.6", lw=1.0, label="true plant state (1 s average)")
    ax.plot(t, ref, "k--", lw=1.2, label="reference derivative")
    for label, est in est_list:
        ax.plot(t, est, lw=1.0, label=label)
    # Scale to the estimates and the reference: the instantaneous plant state
    # jitters (stick-slip, control noise) far beyond them.
    lim = 1.3 * max(np.max(np.abs(ref)), max(np.percentile(np.abs(e), 99.5) for _, e in est_list))
    ax.set_ylim(-lim, lim)
    _time_plot_done(fig, ax, path, ylabel, title)


def paper_figures(out: Union[str, Path], run: BenchRun, s: SampledRun, cases: Dict[str, CaseResult],
                  summary: Dict[str, Any]) -> List[Path]:
    """Draw Figs. 4–12 of the paper as PNG files.

    Parameters
    ----------
    out : str or Path
        Existing folder; the files :data:`FIGURE_FILES` are written into it.
    run : BenchRun
        The 1 kHz log of the bench (Fig. 4, and the true states, 1 s averages).
    s : SampledRun
        The same run at the differentiator's rate.
    cases : dict of str to CaseResult
        ``"constant"`` (Case 1) and ``"adaptive"`` (Case 2).
    summary : dict
        The summary of :func:`sidiff_lab.experiments.paper.reproduce`
        (``normalised_sse`` is drawn as Fig. 5).

    Returns
    -------
    list of Path
        The files written, in the order of :data:`FIGURE_FILES`.
    """
    out = Path(out)
    paths = [out / f for f in FIGURE_FILES]
    c, a = cases["constant"].trace, cases["adaptive"].trace

    fig, ax = plt.subplots(figsize=(9.6, 3.6))
    ax.plot(run.t, run.y_ref, "k--", lw=1.2, label="reference $y_{ref}$")
    ax.plot(run.t, run.y_meas, lw=0.8, label="measured position (1 kHz)")
    ax.plot(s.t - s.h, s.y, ".", ms=2.5, label=f"sampled at h = {s.h} s")
    _time_plot_done(fig, ax, paths[0], "position (m)", "Fig. 4: reference and measured position")

    ns = summary["normalised_sse"]
    fig, axes = plt.subplots(1, 2, figsize=(8, 3.6), sharey=True)
    labels = ["velocity $z_2^a$", "velocity $z_1^b$", "acceleration $z_2^b$"]
    keys = ["velocity_z2a", "velocity_z1b", "acceleration"]
    heights: List[float] = []
    for ax, against in zip(axes, ("reference", "truth")):
        x = np.arange(3)
        bars = [ax.bar(x - 0.3, [1.0, 1.0, 1.0], 0.2, label="Case 1: θ constant"),
                ax.bar(x - 0.1, [ns[against][k] for k in keys], 0.2, label="Case 2: θ adaptive")]
        if "normalised_sse_scaled" in summary:      # the project's scaled law (not the paper's)
            bars.append(ax.bar(x + 0.1, [summary["normalised_sse_scaled"][against][k] for k in keys], 0.2,
                               label="scaled preset (scaled law)"))
        if "normalised_sse_kalman_bank" in summary:  # the untuned bank of Kalman lanes (no cascade)
            bars.append(ax.bar(x + 0.3, [summary["normalised_sse_kalman_bank"][against][k] for k in keys], 0.2,
                               label="robust preset (kalman_bank, untuned)"))
        # A log scale: the ratios span decades (the scaled preset's reached 710), and every bar stays visible.
        ax.set_yscale("log")
        for b in bars:
            ax.bar_label(b, fmt="%.3g", fontsize=6)
        heights += [r.get_height() for b in bars for r in b]
        ax.set_xticks(x)
        ax.set_xticklabels(labels, fontsize=8)
        ax.set_title(f"against the {against}" if against == "truth" else "against the reference derivatives",
                     fontsize=9)
        ax.axhline(1.0, color="k", lw=0.6)
        ax.grid(alpha=0.3, axis="y")
    axes[0].set_ylim(min(heights) / 2.0, max(heights) * 3.0)   # shared: room for the labels above the tallest bar
    axes[0].set_ylabel("SSE / SSE of Case 1 (log scale)")
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, fontsize=8, loc="lower center", ncol=len(names))   # below the bars, not over them
    fig.suptitle("Fig. 5: normalised SSE (Case 1 = 1)")
    _save(fig, paths[1], rect=(0.0, 0.07, 1.0, 1.0))

    for path, tr, case in ((paths[2], c, "constant"), (paths[4], a, "variable")):
        _estimate_plot(path, s.t, [("$z_2^a$", tr.z2_a), ("$z_1^b$", tr.z1_b)], s.v_ref, _smoothed(run, run.v, s.t),
                       "velocity (m/s)", f"Fig. {6 if case == 'constant' else 8}: estimated velocity, θ {case}")
    for path, tr, case in ((paths[3], c, "constant"), (paths[5], a, "variable")):
        _estimate_plot(path, s.t, [("$z_2^b$", tr.z2_b)], s.a_ref, _smoothed(run, run.a, s.t), "acceleration (m/s²)",
                       f"Fig. {7 if case == 'constant' else 9}: estimated acceleration, θ {case}")

    for path, cols, ylabel, title in (
        (paths[6], ("hp_a", "hp_b"), "high-pass output (a: m, b: m/s)", "Fig. 10: HP filter outputs, θ adaptive"),
        (paths[7], ("r_a", "r_b"), "low-pass output r (a: m, b: m/s)", "Fig. 11: LP filter outputs, θ adaptive"),
        (paths[8], ("theta_a", "theta_b"), "θ (dimensionless)", "Fig. 12: θ variations, θ adaptive"),
    ):
        fig, ax = plt.subplots(figsize=(9.6, 3.6))
        for col in cols:
            name, stage = col.split("_")                                # theta_a -> θ^a, as the axis reads
            ax.plot(s.t, getattr(a, col), lw=1.0, label=f"{'θ' if name == 'theta' else name}$^{stage}$")
        _time_plot_done(fig, ax, path, ylabel, title)
    return paths
