# SPDX-License-Identifier: MIT
"""The multi-channel banks: identical cascades for independent channels (a
robot's joints), run over SIMD lanes in C++ (include/sidiff/bank.hpp); and
any method, the robust preset's kalman_bank among them, one C++ object per
channel (:class:`MethodBank`, the counterpart of include/sidiff/method_bank.hpp)."""

from __future__ import annotations

import threading
from typing import Any, Dict, List, Optional, Union

import numpy as np
import numpy.typing as npt

from . import _core
from .cascade import to_core_config
from .config import BaselineConfig, Config
from .differentiator import locked
from .factory import make

__all__ = ["Bank", "BANK_COLUMNS", "MethodBank", "METHOD_BANK_COLUMNS"]

BANK_COLUMNS = ("z1_a", "z2_a", "z1_b", "z2_b", "theta_a", "theta_b", "r_a", "r_b", "hp_a", "hp_b", "valid")
#: What :meth:`MethodBank.process` returns: every method's estimates.
METHOD_BANK_COLUMNS = ("position", "velocity", "acceleration", "valid")


class Bank:
    """``channels`` cascades sharing one configuration.

    Parameters
    ----------
    config : Config
        Validated on construction.
    channels : int
        Number of independent channels (any; split into banks of 16 float or
        8 double lanes, the last one padded with zeros that are discarded).
    dtype : numpy dtype
        ``np.float64`` (lanes of 8) or ``np.float32`` (lanes of 16).

    Notes
    -----
    Thread safety as for :class:`sidiff.Cascade`: the calls of one bank are
    serialised by its own lock, and ``copy.copy``/``copy.deepcopy`` give an
    independent bank in the same state.
    """

    def __init__(self, config: Config, channels: int, dtype: npt.DTypeLike = np.float64) -> None:
        if not isinstance(config, Config):
            raise TypeError("config: a cascade's Config (a method's, such as the robust preset's kalman_bank, runs "
                            "on channels in sidiff.MethodBank)")
        if not isinstance(channels, (int, np.integer)) or channels < 1:
            raise ValueError(f"channels: must be a positive integer, got {channels!r}")
        self.config = config.copy()
        self.channels = int(channels)
        core = to_core_config(self.config)
        first = _core.Bank(core, dtype, channels=self.channels)   # refuses a count beyond kMaxChannels
        self.dtype = first.dtype
        self.width = first.channels
        self._banks = [first] + [_core.Bank(core, dtype) for _ in range(1, (self.channels + self.width - 1) // self.width)]
        self._lock = threading.Lock()

    def __copy__(self) -> "Bank":
        """An independent bank: same configuration, channels and dtype, the same state.

        Returns
        -------
        Bank
            The copy.
        """
        new = Bank(self.config, self.channels, self.dtype)
        new.set_state(self.get_state())
        return new

    def __deepcopy__(self, memo: Optional[Dict[int, Any]] = None) -> "Bank":
        """As :meth:`__copy__` (the copy shares nothing either way)."""
        return self.__copy__()

    @locked
    def process(self, y: npt.ArrayLike) -> Dict[str, npt.NDArray[Any]]:
        """Run over an ``(n, channels)`` array; returns the §9 columns (without
        ``t`` and ``y``) as ``(n, channels)`` arrays, continuing from the
        current state.

        Parameters
        ----------
        y : array_like, shape (n, channels)
            One column of samples per channel, converted to float64.

        Returns
        -------
        dict of str to ndarray
            :data:`BANK_COLUMNS` → ``(n, channels)`` arrays (float64; ``valid`` bool).

        Raises
        ------
        ValueError
            If ``y`` does not have the shape ``(n, channels)``.
        """
        arr = _samples(y, self.channels)
        n = arr.shape[0]
        parts: List[List[npt.NDArray[Any]]] = []
        for i, bank in enumerate(self._banks):
            lo = i * self.width
            block = np.zeros((n, self.width))
            width = min(self.width, self.channels - lo)
            block[:, :width] = arr[:, lo:lo + width]
            parts.append([c[:, :width] for c in bank.process(block)])
        return {name: np.concatenate([p[j] for p in parts], axis=1) for j, name in enumerate(BANK_COLUMNS)}

    @locked
    def reset(self) -> None:
        """Every channel back to the initial state (spec §5)."""
        for b in self._banks:
            b.reset()

    @locked
    def reset_to(self, y0: npt.ArrayLike) -> None:
        """Reset, then seed each channel from its ``y0`` as its first finite sample would.

        Parameters
        ----------
        y0 : array_like, shape (channels,)
            One position per channel; a channel whose ``y0`` is not finite stays unseeded.

        Raises
        ------
        ValueError
            If ``y0`` does not have the shape ``(channels,)``.
        """
        arr = np.ascontiguousarray(y0, dtype=np.float64)
        if arr.shape != (self.channels,):
            raise ValueError(f"y0: must have shape ({self.channels},), got {arr.shape}")
        for i, bank in enumerate(self._banks):
            block = np.zeros(self.width)
            lo = i * self.width
            block[:min(self.width, self.channels - lo)] = arr[lo:lo + self.width]
            bank.reset_to(block)

    @property
    @locked
    def steps(self) -> int:
        """Samples consumed per channel since construction or reset."""
        return int(self._banks[0].steps)

    @locked
    def get_state(self) -> List[Dict[str, Any]]:
        """The state of every channel, in the layout of :meth:`sidiff.Cascade.get_state`.

        Returns
        -------
        list of dict
            One state per channel (restoring channel c's into a :class:`sidiff.Cascade`
            of the same configuration continues that channel).
        """
        states: List[Dict[str, Any]] = []
        for bank in self._banks:
            states += bank.get_state()
        return states[:self.channels]

    @locked
    def set_state(self, state: List[Dict[str, Any]]) -> None:
        """Restore the states from :meth:`get_state`; ``ValueError`` naming the part and no change if invalid.

        Parameters
        ----------
        state : list of dict
            One cascade state per channel, all with the same ``steps``.
        """
        if not isinstance(state, (list, tuple)) or len(state) != self.channels:
            raise ValueError(f"state: must be a list of {self.channels} channel states")
        pads = self.width * len(self._banks) - self.channels
        full = list(state) + [dict(state[-1])] * pads      # padded lanes: any valid state
        blocks = [full[i * self.width:(i + 1) * self.width] for i in range(len(self._banks))]
        saved = [bank.get_state() for bank in self._banks]
        try:
            for bank, block in zip(self._banks, blocks):
                bank.set_state(block)
        except ValueError:
            for bank, old in zip(self._banks, saved):   # nothing changes: put back what was restored
                bank.set_state(old)
            raise


def _samples(y: npt.ArrayLike, channels: int) -> npt.NDArray[np.float64]:
    """``y`` as a C-contiguous float64 ``(n, channels)`` array; ValueError for another shape."""
    arr = np.ascontiguousarray(y, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != channels:
        raise ValueError(f"y: must have shape (n, {channels}), got {arr.shape}")
    return arr


class MethodBank:
    """``channels`` differentiators of one configuration, any method's (the robust preset's kalman_bank among
    them), one C++ object per channel: channel j is, bit for bit, what ``sidiff.make(config)`` gives on
    column j. C++ ``sidiff::MethodBank`` (include/sidiff/method_bank.hpp) is the same; unlike :class:`Bank`,
    which runs the cascade's channels in SIMD lanes, a step costs ``channels`` scalar steps.

    Parameters
    ----------
    config : Config or BaselineConfig
        Validated on construction (``sidiff.preset("robust", h=...)``, for instance).
    channels : int
        Number of independent channels.
    dtype : numpy dtype
        ``np.float64`` or ``np.float32``: the objects' scalar.
    """

    def __init__(self, config: Union[Config, BaselineConfig], channels: int,
                 dtype: npt.DTypeLike = np.float64) -> None:
        if not isinstance(channels, (int, np.integer)) or channels < 1:
            raise ValueError(f"channels: must be a positive integer, got {channels!r}")
        self.config = config.copy()
        self.channels = int(channels)
        self.dtype = np.dtype(dtype)
        self._objects = [make(self.config, dtype=self.dtype) for _ in range(self.channels)]
        self._lock = threading.Lock()

    def __copy__(self) -> "MethodBank":
        """An independent bank: same configuration, channels and dtype, each channel's state copied.

        Returns
        -------
        MethodBank
            The copy (its own C++ objects).
        """
        new = MethodBank(self.config, self.channels, self.dtype)
        with self._lock:
            for mine, theirs in zip(new._objects, self._objects):
                mine.set_state(theirs.get_state())
        return new

    def __deepcopy__(self, memo: Optional[Dict[int, Any]] = None) -> "MethodBank":
        """As :meth:`__copy__` (the copy shares nothing either way)."""
        return self.__copy__()

    @locked
    def process(self, y: npt.ArrayLike) -> Dict[str, npt.NDArray[Any]]:
        """Each channel's object over its column of ``y`` (as :meth:`Bank.process` takes it), from the
        current state.

        Parameters
        ----------
        y : array_like, shape (n, channels)
            The samples, channel j in column j.

        Returns
        -------
        dict of str to ndarray
            Position, velocity, acceleration and ``valid`` (:data:`METHOD_BANK_COLUMNS`), each ``(n, channels)``.

        Raises
        ------
        ValueError
            For another shape than ``(n, channels)``.
        """
        arr = _samples(y, self.channels)
        traces = [d.process(np.ascontiguousarray(arr[:, j])) for j, d in enumerate(self._objects)]
        out = {name: np.stack([np.asarray(getattr(t, name), dtype=np.float64) for t in traces], axis=1)
               for name in METHOD_BANK_COLUMNS[:3]}
        out["valid"] = np.stack([np.asarray(t.valid, dtype=bool) for t in traces], axis=1)
        return out

    @locked
    def reset(self) -> None:
        """Back to the initial state on every channel."""
        for d in self._objects:
            d.reset()
