# SPDX-License-Identifier: MIT
"""``python3 -m sidiff_lab``: see :mod:`sidiff_lab.cli`."""

import sys

from .cli import main

sys.exit(main())
