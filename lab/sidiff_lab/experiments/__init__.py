# SPDX-License-Identifier: MIT
"""Experiments on the simulated bench: the paper's experiment and tuning."""
