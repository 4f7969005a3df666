# SPDX-License-Identifier: MIT
"""The methods compared by the lab: the library's and the lab's own, one adapter each.

The adapters are :class:`sidiff.tuning.Method` objects (a parameter space, defaults,
``make(h, params)``: a runner ``y -> (velocity, acceleration)``); construction
happens in ``make`` and is not timed; the runner's call is what ``ns/sample``
measures (for sidiff and the baselines: the C++ ``process`` call). The
cascade's and the baselines' come from the library
(:func:`sidiff.tuning.spaces.sidiff_methods`, :func:`~sidiff.tuning.spaces.baseline_methods`);
the lab adds the floor, the in-tree prior art and the peer packages.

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
there. The peer packages (pynumdiff, derivative; the filters users pick: filterpy's
Kalman filter and IMM, pykalman, the 1€ filter) run in a worker process with
the interpreter of their own virtual environment (:mod:`sidiff_lab.peers`,
:mod:`sidiff_lab.peer_worker`), which also holds their adapters.
:func:`registry` leaves out what is missing and says so in its notes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache, partial
from types import ModuleType
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np
from numpy.typing import NDArray

from sidiff.tuning.method import Method, Param, Runner, find_method
from sidiff.tuning.spaces import baseline_methods, sidiff_methods

from . import adaptive_window, lipschitz_diff, window_ls
from .peers import PEER_PACKAGES, peer_methods
from .twice import hold_last

__all__ = ["Registry", "registry", "get_method", "PEER_PACKAGES"]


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
        """The method called ``name``, one of :meth:`names` (``KeyError`` if absent: the message lists
        those there are).

        Parameters
        ----------
        name : str
            Name of the method.

        Returns
        -------
        Method
            The method.
        """
        return find_method(self.methods, name)


# ---------------------------------------------------------------------------
# The floor: plain backward differences (always available)
# ---------------------------------------------------------------------------

def _naive_factory(h: float, params: Dict[str, float]) -> Runner:
    def run(y: NDArray[np.float64]) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
        y = hold_last(y)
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
                  "not tuned: v_k = (y_k − y_{k−1})/h, a_k = (v_k − v_{k−1})/h, the floor any method must beat "
                  "(a bad sample is replaced by the last good one); "
                  "refers to t_{k−1/2} and t_{k−1}, so it lags (compared at t_{k+1} like every causal method)",
                  "NumPy call")


# ---------------------------------------------------------------------------
# Prior art for the scaled law: Seeber and Haimovich's linear adaptive differentiator (numba)
# ---------------------------------------------------------------------------

def _in_tree_factory(run: Callable[..., Tuple[NDArray[np.float64], NDArray[np.float64]]], h: float,
                     params: Dict[str, float]) -> Runner:
    """The runner of an in-tree numba method: its module's ``run`` at ``h`` with ``params``."""
    return partial(run, h=h, params=dict(params))


def _fixed_space(space: Tuple[Param, ...], h: float) -> Tuple[Param, ...]:
    return space


def _fixed_default(default: Dict[str, float], h: float) -> Dict[str, float]:
    return dict(default)


def _in_tree(name: str, after: str, module: ModuleType, note: str) -> Method:
    """An in-tree method from its module's ``run`` and its box: ``SPACE`` and ``DEFAULT`` (the same at every
    h), else ``space(h)`` and ``default(h)``."""
    space = partial(_fixed_space, module.SPACE) if hasattr(module, "SPACE") else module.space
    default = partial(_fixed_default, module.DEFAULT) if hasattr(module, "DEFAULT") else module.default
    return Method(name, "reference", True, f"in-tree (numba), after {after}", space, default,
                  partial(_in_tree_factory, module.run), note, "numba call")


def _in_tree_methods() -> List[Method]:
    return [
        _in_tree("seeber-haimovich", "Seeber & Haimovich 2023", adaptive_window,
                 "the linear adaptive differentiator of Seeber & Haimovich (Automatica 148, 2023): a backward "
                 "difference whose window follows an on-line noise-bound estimate (sidiff_lab.adaptive_window), "
                 "applied twice; L, L_a and the memories (≤ 64 samples) tuned"),
        _in_tree("aldana-lopez", "Aldana-López et al. 2025", lipschitz_diff,
                 "the optimal robust exact differentiator with Lipschitz-continuous output of Aldana-López, "
                 "Seeber, Haimovich & Gómez-Gutiérrez (IEEE TAC 2025): the adaptive window of seeber-haimovich "
                 "followed by an implicitly discretised sliding-mode filter of gain γ "
                 "(sidiff_lab.lipschitz_diff), applied twice; L, γ and the memories (≤ 64 samples) tuned"),
        _in_tree("window-ls", "the abstract of Pavlov & Ruderman 2026", window_ls,
                 "a least-squares line held inside a noise band ±δ over the widest window of past samples the "
                 "band admits (sidiff_lab.window_ls), applied twice: our reading of the constrained least squares "
                 "with window adaptation of Pavlov & Ruderman (arXiv 2603.27615), whose method section we could "
                 "not consult, so not necessarily the authors' algorithm; δ, δ_a and the caps (≤ 64) tuned"),
    ]


# ---------------------------------------------------------------------------
# Peer libraries: pynumdiff and derivative, in their own interpreter
# ---------------------------------------------------------------------------
# Their adapters live in peer_worker.py, a standalone script run by the
# interpreter of .venv-peers; sidiff_lab.peers talks to it and builds the
# Method objects (:func:`sidiff_lab.peers.peer_methods`).


# ---------------------------------------------------------------------------

def registry(peers: bool = True, baselines: bool = True, peer_python: Optional[str] = None) -> Registry:
    """Every available method, and one note per package left out.

    Parameters
    ----------
    peers : bool, optional
        Include the peer packages (:data:`PEER_PACKAGES`) when their
        interpreter has them (they run in a worker process of their own:
        :mod:`sidiff_lab.peers`).
    baselines : bool, optional
        Include the baselines of ``sidiff.baselines``.
    peer_python : str, optional
        Interpreter of the peers' virtual environment (default: the
        ``SIDIFF_PEER_PYTHON`` environment variable, else
        ``.venv-peers/bin/python`` if it exists).

    Returns
    -------
    Registry
        The methods, notes and versions.
    """
    notes: List[str] = []
    versions: Dict[str, str] = {}
    methods = sidiff_methods() + [_naive_method()] + _in_tree_methods()
    if baselines:
        methods += baseline_methods()
        versions["sidiff.baselines"] = "in-tree"
    if peers:
        found, peer_notes, peer_versions = peer_methods(peer_python)
        methods += found
        notes += peer_notes
        versions.update(peer_versions)
    else:
        notes.append(f"peer packages ({', '.join(PEER_PACKAGES)}): left out (--no-peers)")
    return Registry(methods, notes, versions)


@lru_cache(maxsize=4)
def _cached(peers: bool, baselines: bool, peer_python: Optional[str]) -> Registry:
    return registry(peers, baselines, peer_python)


def get_method(name: str, peers: bool = True, baselines: bool = True, peer_python: Optional[str] = None) -> Method:
    """The method called ``name`` (registry built once per process).

    Parameters
    ----------
    name : str
        Name of the method.
    peers : bool, optional
        Include the peer packages in the registry.
    baselines : bool, optional
        Include the baselines of ``sidiff.baselines`` in the registry.
    peer_python : str, optional
        Interpreter of the peers' virtual environment (see :func:`registry`).

    Returns
    -------
    Method
        The method (``KeyError`` if not available).
    """
    return _cached(peers, baselines, peer_python).get(name)
