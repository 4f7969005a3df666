# SPDX-License-Identifier: MIT
"""The toy method's reference class (tests/toy/toy_method.hpp): the one class a new method's author
adds to python/sidiff/reference.py. tests/python/test_toy_method.py puts the lines below the mark
into a copy of that file, just above ``REFERENCE_CLASSES``, where they run in its namespace.

Not importable on its own: defining the class registers the method, and the library's registry
(built without the toy) refuses a method it lacks (tests/python/test_config.py checks that).
"""

from typing import Any, Dict, Mapping, Tuple  # noqa: F401  (reference.py has these names)

from sidiff.reference import BaselineReference, check_param  # noqa: F401

# -- the lines added to python/sidiff/reference.py ------------------------------------------------


class ReferenceToy(BaselineReference):
    """The tests' α-β tracker (tests/toy/toy_method.hpp), in the C++ operation order."""

    method = "toy"
    _layout = {"x": None, "v": None}

    def _setup(self, p: Dict[str, Any]) -> None:
        self._k1 = float(p["k1"])
        self._k2_h = float(p["k2"]) / self._h                     # k2 / h, as the C++ constructor

    def _zero(self) -> None:
        self.x = self.v = 0.0

    def _seed(self, y: float) -> None:
        self.x, self.v = y, 0.0

    def _advance(self, y: float, finite: bool) -> Tuple[float, float, float]:
        p = self.x + self._h * self.v                             # prediction
        r = y - p if finite else 0.0                              # residual (none without a sample)
        self.x = p + self._k1 * r
        self.v = self.v + self._k2_h * r
        return self.x, self.v, 0.0

    def _values(self) -> Dict[str, Any]:
        return {"x": self.x, "v": self.v}

    def _load(self, v: Dict[str, Any]) -> None:
        self.x, self.v = v["x"], v["v"]

    @staticmethod
    def _defaults(h: float) -> Dict[str, Any]:
        return {"k1": 0.5, "k2": 0.1}

    @staticmethod
    def _check(p: Mapping[str, Any], h: float) -> None:
        check_param(p, "k1")
        check_param(p, "k2")

    @staticmethod
    def _space(h: float) -> Dict[str, Tuple[float, float, bool]]:
        return {"k1": (0.01, 1.0, True), "k2": (1e-4, 1.0, True)}
