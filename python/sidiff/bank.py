"""The multi-channel bank: identical cascades for independent channels (a
robot's joints), run over SIMD lanes in C++ (include/sidiff/bank.hpp)."""

from __future__ import annotations

from typing import Any, Dict, List, Type, Union

import numpy as np
import numpy.typing as npt

from . import _core
from .cascade import to_core_config
from .config import Config

__all__ = ["Bank", "BANK_COLUMNS"]

BANK_COLUMNS = ("z1_a", "z2_a", "z1_b", "z2_b", "theta_a", "theta_b", "r_a", "r_b", "hp_a", "hp_b", "valid")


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
    """

    def __init__(self, config: Config, channels: int, dtype: npt.DTypeLike = np.float64) -> None:
        if not isinstance(channels, (int, np.integer)) or channels < 1:
            raise ValueError(f"channels: must be a positive integer, got {channels!r}")
        dt = np.dtype(dtype)
        cls: Union[Type[_core.BankD8], Type[_core.BankF16]]
        if dt == np.float64:
            cls = _core.BankD8
        elif dt == np.float32:
            cls = _core.BankF16
        else:
            raise ValueError(f"dtype: must be float64 or float32, got {dt}")
        self.config = config.copy()
        self.channels = int(channels)
        self.dtype = dt
        self.width = cls.channels
        core = to_core_config(self.config)
        self._banks = [cls(core) for _ in range((self.channels + self.width - 1) // self.width)]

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
        arr = np.ascontiguousarray(y, dtype=np.float64)
        if arr.ndim != 2 or arr.shape[1] != self.channels:
            raise ValueError(f"y: must have shape (n, {self.channels}), got {arr.shape}")
        n = arr.shape[0]
        parts: List[List[npt.NDArray[Any]]] = []
        for i, bank in enumerate(self._banks):
            lo = i * self.width
            block = np.zeros((n, self.width))
            width = min(self.width, self.channels - lo)
            block[:, :width] = arr[:, lo:lo + width]
            parts.append([c[:, :width] for c in bank.process(block)])
        return {name: np.concatenate([p[j] for p in parts], axis=1) for j, name in enumerate(BANK_COLUMNS)}

    def reset(self) -> None:
        """Every channel back to the initial state (spec §5)."""
        for b in self._banks:
            b.reset()
