# SPDX-License-Identifier: MIT
"""Three invariances a user of a differentiator relies on, measured on the library's configurations as
they come (a preset, or a method's defaults at h), untuned:

- **scale**: the same data in another unit (y multiplied by c) gives every estimate multiplied by c, to
  rounding: :func:`scale_error` is max |v(c·y)/c − v(y)| over max |v(y)| on a noisy sine, for c = 10³
  and 10⁻³ (≤ 1e-9 holds: a linear method's error is ~1e-15; an absolute noise level in the input's
  unit shows as an error of order 1);
- **sine response**: a noise-free sine at any frequency below a tenth of the sampling rate comes out
  with a settled velocity amplitude between 0.95 and 1.05 of the true one (no resonance, no heavy
  smoothing where there is no noise to fight): :func:`sine_gain`, at amplitudes 1 and 0.01;
- **standstill**: an encoder (y rounded to 10 µm) that moves, stands still, then moves again at
  0.1 m/s is followed after a long rest as after a short one: :func:`standstill_error`, the worst
  position error from 0.5 s to 2 s after the restart, after rests of 1 s and 30 s (holds when the
  30 s one is at most 1.5 times the 1 s one plus one count).

    python3 -m sidiff_lab invariances --out results/invariances [--quick]

writes ``invariances.json`` and ``invariances.md`` (the tables and which invariance holds). Every
number comes from fixed inputs (seeded noise, sines of the portable :func:`sidiff.signals.portable_sin`, the
same bits on every CPU): two runs give the same report.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Callable, Dict, List, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from sidiff.config import default_config, preset
from sidiff.factory import make
from sidiff.signals import portable_cos, portable_sin

from .machine import machine, provenance

__all__ = ["CONFIGS", "GAIN_BAND", "H_S", "InvarianceRow", "frequencies", "run", "scale_error", "sine_gain",
           "standstill_error"]

FloatArray = NDArray[np.float64]
#: Makes a differentiator for a sampling period: ``process(y)`` returns a trace with ``velocity`` and
#: ``position`` arrays.
Maker = Callable[[float], Any]

#: The configurations measured: the presets that need only h (``robust``, kalman_bank's defaults, and
#: ``scaled``, the scaled law's cascade tuned once per h, which was named ``robust`` before), and the
#: baselines' defaults at h.
CONFIGS: Dict[str, Maker] = {
    "robust": lambda h: make(preset("robust", h=h)),
    "scaled": lambda h: make(preset("scaled", h=h)),
    "baseline-kalman": lambda h: make(default_config("kalman", h)),
    "baseline-lowpass_diff": lambda h: make(default_config("lowpass_diff", h)),
    "baseline-hgo": lambda h: make(default_config("hgo", h)),
}
H_S = (0.001, 0.01)
#: Settled velocity amplitude over the true one that counts as following a sine.
GAIN_BAND = (0.95, 1.05)
AMPLITUDES = (1.0, 0.01)
SCALES = (1e3, 1e-3)
SCALE_TOLERANCE = 1e-9
REST_S = (1.0, 30.0)
COUNT_M = 1e-5


def frequencies(h: float, per_decade: int = 4) -> List[float]:
    """Geometrically spaced test frequencies from 0.1 Hz to a tenth of the sampling rate.

    Parameters
    ----------
    h : float
        Sampling period [s].
    per_decade : int, optional
        Frequencies per decade.

    Returns
    -------
    list of float
        [Hz], the last one 0.1 / h.
    """
    top = 0.1 / h
    n = int(round(per_decade * math.log10(top / 0.1)))
    return [0.1 * (top / 0.1) ** (i / n) for i in range(n + 1)] if n > 0 else [top]


def sine_gain(diff: Any, h: float, freq: float, amplitude: float) -> Tuple[float, float]:
    """The settled velocity amplitude of ``diff`` on ``amplitude``·sin(2π f t) over the true 2π f·amplitude.

    The run lasts 8 periods and at least 20 s; the velocity over the last 3 periods (and at least its
    last quarter) is fitted by least squares with a sine and a cosine at ``freq`` and a constant.

    Parameters
    ----------
    diff : differentiator
        In its initial state; ``process(y).velocity``, row k being the estimate at t = (k+1)·h.
    h : float
        Sampling period [s].
    freq : float
        [Hz].
    amplitude : float
        Of the position.

    Returns
    -------
    (float, float)
        The gain, and the fit's residual RMS over the fitted amplitude (0 for a linear method).
    """
    omega = 2.0 * math.pi * freq
    n = int(math.ceil(max(8.0 / freq, 20.0) / h))
    t = h * np.arange(1, n + 1, dtype=np.float64)   # t of row k: (k+1)·h (spec §9); y_k sampled at k·h
    y = amplitude * portable_sin(omega * h * np.arange(n, dtype=np.float64))
    v = np.asarray(diff.process(y).velocity, dtype=np.float64)
    keep = max(int(round(3.0 / freq / h)), n // 4)
    tt, vv = t[-keep:], v[-keep:]
    basis = np.column_stack([portable_sin(omega * tt), portable_cos(omega * tt), np.ones_like(tt)])
    coef, *_ = np.linalg.lstsq(basis, vv, rcond=None)
    fitted = math.hypot(coef[0], coef[1])
    residual = float(np.sqrt(np.mean((vv - basis @ coef) ** 2)))
    return fitted / (omega * amplitude), residual / fitted if fitted > 0 else math.inf


def scale_error(maker: Maker, h: float, c: float, seed: int = 0) -> float:
    """max |v(c·y)/c − v(y)| / max |v(y)| on a 5 mm sine at 0.5 Hz with 0.1 mm of seeded Gaussian noise, 20 s.

    Parameters
    ----------
    maker : callable
        ``maker(h)``: a differentiator in its initial state.
    h : float
        Sampling period [s].
    c : float
        The change of unit.
    seed : int, optional
        Of the noise.

    Returns
    -------
    float
        0 for an exactly scale-invariant method.
    """
    n = int(round(20.0 / h))
    k = np.arange(n, dtype=np.float64)
    y = 5e-3 * portable_sin(2.0 * math.pi * 0.5 * h * k) + 1e-4 * np.random.default_rng(seed).standard_normal(n)
    v = np.asarray(maker(h).process(y).velocity, dtype=np.float64)
    vc = np.asarray(maker(h).process(c * y).velocity, dtype=np.float64)
    return float(np.max(np.abs(vc / c - v)) / np.max(np.abs(v)))


def standstill_error(maker: Maker, h: float, rest_s: float) -> float:
    """The worst position error from 0.5 s to 2 s after a restart, on an encoder of 10 µm counts.

    The encoder moves 1 s at 0.1 m/s, stands still ``rest_s``, then moves at 0.1 m/s for 2 s.

    Parameters
    ----------
    maker, h : callable, float
        ``maker(h)`` makes a differentiator in its initial state for the sampling period h [s].
    rest_s : float
        The standstill [s].

    Returns
    -------
    float
        [m].
    """
    n_move, n_rest, n_after = int(round(1.0 / h)), int(round(rest_s / h)), int(round(2.0 / h))
    x = np.concatenate([0.1 * h * np.arange(n_move), np.full(n_rest, 0.1 * h * n_move),
                        0.1 * h * (n_move + np.arange(n_after))])
    y = np.round(x / COUNT_M) * COUNT_M
    z = np.asarray(maker(h).process(y).position, dtype=np.float64)
    # Row k estimates the position at t = (k+1)·h, that is x at sample k+1.
    truth = np.concatenate([x[1:], [x[-1] + 0.1 * h]])
    start = n_move + n_rest
    window = slice(start + int(round(0.5 / h)), start + n_after)
    return float(np.max(np.abs(z[window] - truth[window])))


@dataclass(frozen=True)
class InvarianceRow:
    """One configuration at one h: the three measurements and whether each invariance holds.

    Parameters
    ----------
    config : str
        The configuration's name (a key of :data:`CONFIGS`).
    h : float
        Sampling period [s].
    gains : tuple of (float, float, float, float)
        (amplitude, frequency [Hz], gain, residual) of every sine (:func:`sine_gain`).
    scales : tuple of (float, float)
        (c, error) of every change of unit (:func:`scale_error`).
    rests : tuple of (float, float)
        (rest [s], error [m]) of every standstill (:func:`standstill_error`), shortest first.
    """

    config: str
    h: float
    gains: Tuple[Tuple[float, float, float, float], ...]
    scales: Tuple[Tuple[float, float], ...]
    rests: Tuple[Tuple[float, float], ...]

    @property
    def worst_gain(self) -> Tuple[float, float]:
        """The lowest and the highest gain over every sine."""
        g = [row[2] for row in self.gains]
        return min(g), max(g)

    @property
    def gain_holds(self) -> bool:
        """Every sine's gain within :data:`GAIN_BAND`."""
        lo, hi = self.worst_gain
        return GAIN_BAND[0] <= lo and hi <= GAIN_BAND[1]

    @property
    def scale_holds(self) -> bool:
        """Every change of unit's error at most :data:`SCALE_TOLERANCE`."""
        return all(e <= SCALE_TOLERANCE for _, e in self.scales)

    @property
    def standstill_holds(self) -> bool:
        """The longest rest's error at most 1.5 times the shortest's plus one count."""
        short, long = self.rests[0][1], self.rests[-1][1]
        return long <= 1.5 * short + COUNT_M


def measure(name: str, maker: Maker, h: float, freqs: Sequence[float]) -> InvarianceRow:
    """The three measurements of one configuration at one h.

    Parameters
    ----------
    name : str
        A key of :data:`CONFIGS` (or any name for ``maker``).
    maker : callable
        ``maker(h)``: a differentiator in its initial state.
    h : float
        Sampling period [s].
    freqs : sequence of float
        The sines' frequencies [Hz].

    Returns
    -------
    InvarianceRow
    """
    gains = tuple((a, f, *sine_gain(maker(h), h, f, a)) for a in AMPLITUDES for f in freqs)
    scales = tuple((c, scale_error(maker, h, c)) for c in SCALES)
    rests = tuple((r, standstill_error(maker, h, r)) for r in REST_S)
    return InvarianceRow(name, h, gains, scales, rests)


def _yes(ok: bool) -> str:
    return "holds" if ok else "**fails**"


def report(rows: Sequence[InvarianceRow], head: Sequence[str]) -> str:
    """The markdown report: one summary table, then each configuration's sine response.

    Parameters
    ----------
    rows : sequence of InvarianceRow
        The measurements.
    head : sequence of str
        The lines that open it (:func:`sidiff_lab.machine.provenance`).

    Returns
    -------
    str
        Markdown.
    """
    out = ["# Invariances of the untuned configurations", "", *head,
           f"Sine: settled velocity amplitude over the true one, noise-free, amplitudes {AMPLITUDES}, "
           f"0.1 Hz to a tenth of the sampling rate; holds within {GAIN_BAND[0]}–{GAIN_BAND[1]}. Scale: "
           f"max |v(c·y)/c − v(y)| / max |v(y)|, c = {SCALES}; holds at ≤ {SCALE_TOLERANCE:g}. Standstill: "
           f"worst position error 0.5–2 s after a restart at 0.1 m/s on 10 µm counts, after rests of "
           f"{REST_S[0]:g} s and {REST_S[-1]:g} s.", "",
           "| configuration | h [s] | sine gain min / max | sine | scale error (worst) | scale | "
           f"standstill error {REST_S[0]:g} s / {REST_S[-1]:g} s [m] | standstill |",
           "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lo, hi = r.worst_gain
        out.append(f"| {r.config} | {r.h:g} | {lo:.3g} / {hi:.3g} | {_yes(r.gain_holds)} | "
                   f"{max(e for _, e in r.scales):.2g} | {_yes(r.scale_holds)} | "
                   f"{r.rests[0][1]:.2g} / {r.rests[-1][1]:.2g} | {_yes(r.standstill_holds)} |")
    for r in rows:
        freqs = sorted({f for _, f, _, _ in r.gains})
        out += ["", f"## {r.config}, h = {r.h:g} s: sine gain", "",
                "| amplitude | " + " | ".join(f"{f:.3g} Hz" for f in freqs) + " |",
                "|---|" + "---|" * len(freqs)]
        for a in AMPLITUDES:
            g = {f: gain for amp, f, gain, _ in r.gains if amp == a}
            out.append(f"| {a:g} | " + " | ".join(f"{g[f]:.3g}" for f in freqs) + " |")
    return "\n".join(out) + "\n"


def run(out: Path, quick: bool = False, command: str = "python3 -m sidiff_lab invariances") -> List[InvarianceRow]:
    """Measure every configuration of :data:`CONFIGS` at every h of :data:`H_S` and write the report.

    Parameters
    ----------
    out : Path
        Folder of ``invariances.json`` and ``invariances.md`` (created).
    quick : bool, optional
        h = 0.01 s only, two frequencies a decade.
    command : str, optional
        The command line, for the report's head.

    Returns
    -------
    list of InvarianceRow
    """
    start = time.perf_counter()
    hs = (0.01,) if quick else H_S
    rows = [measure(name, maker, h, frequencies(h, 2 if quick else 4)) for h in hs for name, maker in CONFIGS.items()]
    seconds = time.perf_counter() - start
    out.mkdir(parents=True, exist_ok=True)
    where = machine()
    (out / "invariances.json").write_text(json.dumps({"rows": [dict(asdict(r), gain_holds=r.gain_holds,
                                                                    scale_holds=r.scale_holds,
                                                                    standstill_holds=r.standstill_holds)
                                                               for r in rows],
                                                      "machine": where, "seconds": seconds, "command": command},
                                                     indent=1) + "\n", encoding="utf-8")
    (out / "invariances.md").write_text(report(rows, provenance(command, seconds, where)), encoding="utf-8")
    return rows
