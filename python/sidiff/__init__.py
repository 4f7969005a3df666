"""sidiff: the θ-adaptive semi-implicit homogeneous differentiator of Michel,
Ghanes, Plestan, Aoustin and Barbot, with a C++ core and a NumPy reference.

>>> import numpy as np, sidiff
>>> cascade = sidiff.Cascade(sidiff.preset("paper-adaptive"))
>>> trace = cascade.process(0.04 * np.sin(0.15 * 0.2 * np.arange(1000)))
>>> trace.velocity.shape
(1000,)
"""

from .config import (Adaptation, Config, ConfigError, PRESETS, Stage, Stages,
                     paper_adaptive, paper_constant, preset)
from .trace import COLUMNS, Estimate, Trace
from .reference import ReferenceCascade

try:
    from . import _core
    from .cascade import Cascade
    from .bank import Bank
except ImportError as exc:  # the extension is built by `make build`
    # mypy checks the package with the module's stubs (_core/*.pyi), so these
    # fallbacks redefine names it already knows: hence the ignores.
    _core = None  # type: ignore[assignment]
    _import_error = exc

    class Cascade:  # type: ignore[no-redef]
        """Placeholder raising a clear error when the C++ module is not built.

        Parameters
        ----------
        *args, **kwargs : object
            Ignored.
        """

        def __init__(self, *args: object, **kwargs: object) -> None:
            raise ImportError(f"sidiff._core is not built (run `make build`): {_import_error}")

    class Bank:  # type: ignore[no-redef]
        """Placeholder raising a clear error when the C++ module is not built.

        Parameters
        ----------
        *args, **kwargs : object
            Ignored.
        """

        def __init__(self, *args: object, **kwargs: object) -> None:
            raise ImportError(f"sidiff._core is not built (run `make build`): {_import_error}")

__version__ = "0.1.0"

__all__ = [
    "Adaptation", "Bank", "Cascade", "COLUMNS", "Config", "ConfigError", "Estimate",
    "PRESETS", "ReferenceCascade", "Stage", "Stages", "Trace",
    "paper_adaptive", "paper_constant", "preset",
]
