# SPDX-License-Identifier: MIT
"""``python3 -m sidiff``: see :mod:`sidiff.cli`."""

import sys

from .cli import main

sys.exit(main())
