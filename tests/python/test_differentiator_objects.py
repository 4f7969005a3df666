# SPDX-License-Identifier: MIT
"""The Python objects around the C++ differentiators: copies are independent,
one object shared between threads gives whole calls, and ``process`` takes
1-D input only — the same in every backend."""

from __future__ import annotations

import copy
import threading

import numpy as np
import pytest

from sidiff import Cascade, ReferenceCascade, preset
from sidiff.baselines import default_config, make as make_baseline

Y = 0.04 * np.sin(0.15 * 0.2 * np.arange(400)) + 1e-4 * np.random.default_rng(3).standard_normal(400)


def _objects():
    yield Cascade(preset("paper-adaptive"))
    yield Cascade(preset("paper-adaptive"), dtype=np.float32)
    yield make_baseline(default_config("kalman", 0.2))


@pytest.mark.parametrize("how", [copy.copy, copy.deepcopy])
@pytest.mark.parametrize("index", range(3))
def test_a_copy_has_its_own_state(how, index):
    d = list(_objects())[index]
    d.process(Y[:100])
    c = how(d)
    assert type(c) is type(d) and c.dtype == d.dtype and c.core is not d.core
    assert c.get_state() == d.get_state()
    # Both continue the same way from the copied state (bit for bit) ...
    a, b = d.process(Y[100:]), c.process(Y[100:])
    for name in a.COLUMNS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    # ... and a step of one does not move the other.
    before = c.get_state()
    d.step(0.5)
    assert c.get_state() == before and d.get_state() != before


def test_one_object_shared_between_threads_gives_whole_calls():
    # Without the object's lock the threads' process calls interleave inside one C++ object (the GIL is
    # released), and each trace's t column (from the step counter) comes out garbled.
    shared = Cascade(preset("paper-adaptive"))
    y = np.tile(Y, 25)                       # 10,000 samples per call: long enough to overlap
    n_threads, calls = 4, 3
    traces = []
    lock = threading.Lock()

    def work():
        for _ in range(calls):
            t = shared.process(y)
            with lock:
                traces.append(t.t)

    threads = [threading.Thread(target=work) for _ in range(n_threads)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert shared.steps == n_threads * calls * len(y)
    h = shared.config.h
    starts = sorted(int(round(t[0] / h)) - 1 for t in traces)
    # Each call is a whole block of consecutive steps, and the blocks tile the run.
    assert starts == [k * len(y) for k in range(n_threads * calls)]
    for t in traces:
        k0 = int(round(t[0] / h)) - 1
        np.testing.assert_array_equal(t, (np.arange(k0, k0 + len(y), dtype=np.float64) + 1.0) * h)


@pytest.mark.parametrize("bad", [0.5, np.float64(0.5), [[0.1, 0.2]], np.zeros((2, 2))])
def test_process_takes_one_dimensional_input_in_every_backend(bad):
    for d in (Cascade(preset("paper-constant")), ReferenceCascade(preset("paper-constant")),
              make_baseline(default_config("kalman", 0.2))):
        with pytest.raises(ValueError, match="1-D"):
            d.process(bad)
        assert d.get_state()["steps"] == 0            # nothing consumed


def test_a_bank_copies_and_serialises_its_calls_too():
    from sidiff import Bank
    bank = Bank(preset("paper-adaptive"), 3)
    y = np.stack([Y, 2 * Y, -Y], axis=1)
    bank.process(y[:50])
    twin = copy.deepcopy(bank)
    assert twin.get_state() == bank.get_state()
    a, b = bank.process(y[50:]), twin.process(y[50:])
    for name in a:
        np.testing.assert_array_equal(a[name], b[name])
    threads = [threading.Thread(target=bank.process, args=(np.tile(y, (10, 1)),)) for _ in range(4)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert bank.steps == len(Y) + 4 * 10 * len(Y)
    # Whole calls in some order: the state is that of one run over all the samples (the input repeats).
    solo = Bank(preset("paper-adaptive"), 3)
    solo.process(y)
    solo.process(np.tile(y, (40, 1)))
    assert solo.get_state() == bank.get_state()
