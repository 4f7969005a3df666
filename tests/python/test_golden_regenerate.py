# SPDX-License-Identifier: MIT
"""The committed golden files are what the documented command writes:
`make golden` (tests/data/generate_golden.py, the NumPy reference) run into
a fresh folder reproduces every committed file, the cascade's and the
baselines', inputs, outputs and manifest, byte for byte, and no other.
So a golden file edited by hand, or rewritten from C++ output, fails here
even when the C++ comparison (golden_compare) still passes."""

from pathlib import Path

import generate_golden

GOLDEN = Path(__file__).resolve().parents[1] / "data" / "golden"


def test_regenerating_the_golden_files_reproduces_the_committed_ones_byte_for_byte(tmp_path):
    out = tmp_path / "golden"
    assert generate_golden.main(out, quiet=True) == 0
    fresh = {p.name for p in out.iterdir()}
    committed = {p.name for p in GOLDEN.iterdir() if p.suffix in (".csv", ".txt")}
    assert fresh == committed
    assert any(n.endswith(".out.csv") and not n.startswith("baseline_") for n in fresh)   # the cascade's files
    assert any(n.startswith("baseline_") for n in fresh)
    differ = sorted(n for n in fresh if (out / n).read_bytes() != (GOLDEN / n).read_bytes())
    assert differ == [], f"regenerated files differ from the committed ones: {differ[:5]}"
