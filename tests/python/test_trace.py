# SPDX-License-Identifier: MIT
"""One row type and one trace type for every method (sidiff.trace): the cascade and each baseline, in
either backend, return `Estimate` and `Trace` carrying their method's columns."""

import copy
import pickle

import numpy as np
import pytest

import sidiff
from sidiff.baselines import METHODS, default_config, make
from sidiff.trace import BASELINE_COLUMNS, COLUMNS, Estimate, Trace

Y = 0.01 * np.sin(0.05 * np.arange(200))


def _differentiators():
    cfg = sidiff.preset("scaled", h=0.01)
    yield "cascade", COLUMNS, sidiff.Cascade(cfg), sidiff.ReferenceCascade(cfg)
    for m in METHODS:
        c = default_config(m, 0.01)
        yield m, BASELINE_COLUMNS, make(c), make(c, backend="reference")


@pytest.mark.parametrize("name,columns,cpp,ref", list(_differentiators()), ids=lambda v: v if isinstance(v, str) else "")
def test_every_method_returns_the_one_row_and_trace_type_in_its_columns(name, columns, cpp, ref):
    for d in (cpp, ref):
        tr = d.process(Y)
        assert type(tr) is Trace and tr.COLUMNS == columns and d.COLUMNS == columns and len(tr) == Y.size
        row = d.step(0.5)
        assert type(row) is Estimate and row.COLUMNS == columns
        # The motion estimates under the same names whatever the method's columns are.
        for motion, cascade_column in (("position", "z1_a"), ("velocity", "z2_a"), ("acceleration", "z2_b")):
            column = motion if motion in columns else cascade_column
            np.testing.assert_array_equal(getattr(tr, motion), getattr(tr, column))
            assert getattr(row, motion) == getattr(row, column)
        assert tr.valid.dtype == np.bool_ and tr.t.dtype == np.float64
    # The per-step rows stack into the trace process gives, bit for bit.
    cpp.reset()
    stepped = Trace.from_estimates([cpp.step(v) for v in Y])
    cpp.reset()
    whole = cpp.process(Y)
    for c in columns:
        np.testing.assert_array_equal(getattr(stepped, c), getattr(whole, c))


def test_rows_and_traces_check_their_columns_and_survive_copies_and_pickles():
    tr = sidiff.Cascade(sidiff.preset("paper-adaptive")).process(Y)
    for other in (copy.deepcopy(tr), pickle.loads(pickle.dumps(tr))):
        assert other.COLUMNS == tr.COLUMNS and np.array_equal(other.z1_b, tr.z1_b)
    row = Estimate(BASELINE_COLUMNS, (0.01, 1.0, 1.0, 2.0, 3.0, True))
    assert pickle.loads(pickle.dumps(row)) == row and hash(row) == hash(copy.copy(row))
    assert row.velocity == 2.0 and row.as_dict()["acceleration"] == 3.0
    with pytest.raises(AttributeError, match="immutable"):
        row.velocity = 1.0
    with pytest.raises(AttributeError, match="no column 'z1_a'"):
        row.z1_a
    with pytest.raises(AttributeError, match="no column 'theta_a'"):
        Trace.from_estimates([row]).theta_a
    with pytest.raises(ValueError, match="one value per column"):
        Estimate(BASELINE_COLUMNS, (0.0, 1.0))
    with pytest.raises(ValueError, match="columns: must be t, y"):
        Trace(("y", "t", "valid"), [[], [], []])
    with pytest.raises(ValueError, match="position, velocity and acceleration"):
        Trace(("t", "y", "speed", "valid"), [[], [], [], []])
    with pytest.raises(ValueError, match="one length"):
        Trace(BASELINE_COLUMNS, [[0.0], [1.0], [1.0], [2.0], [3.0], []])
    with pytest.raises(ValueError, match="same columns"):
        Trace.concatenate([tr, Trace.from_estimates([row])])
    with pytest.raises(ValueError, match="columns: needed"):
        Trace.from_estimates([])
    empty = Trace.from_estimates([], COLUMNS)
    assert len(empty) == 0 and empty.COLUMNS == COLUMNS
