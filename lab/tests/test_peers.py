# SPDX-License-Identifier: MIT
"""The bridge to the peer libraries (sidiff_lab.peers, sidiff_lab.peer_worker).

The worker runs here with Debian's /usr/bin/python3, which has NumPy but not
the peer packages: the worker's own ``selftest-central`` method is always
there, so the bridge is tested without network access. (The peers
themselves are tried by ``make compare``, which installs them.)
"""

import io
import os
import signal
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from sidiff_lab import peer_worker as pw
from sidiff_lab import peers
from sidiff.tuning.method import Method

PYTHON = "/usr/bin/python3"

pytestmark = pytest.mark.skipif(not Path(PYTHON).exists(), reason="needs Debian's /usr/bin/python3")


@pytest.fixture()
def client():
    c = peers.PeerClient(PYTHON)
    yield c
    c.close()


def _signal(n=500, h=0.02, seed=3):
    t = np.arange(n) * h
    rng = np.random.default_rng(seed)
    return 0.04 * np.sin(0.15 * t) + 1e-4 * rng.standard_normal(n)


def _central(x, h, k):
    # Written independently of the worker's loop, with the same IEEE-754
    # operations per element: (x[i+j] - x[i-j]) / (2*j*h), j = min(k, i, n-1-i),
    # and first differences at both ends.
    n = len(x)
    d = np.empty(n)
    for i in range(n):
        if i == 0:
            d[i] = (x[1] - x[0]) / h
        elif i == n - 1:
            d[i] = (x[n - 1] - x[n - 2]) / h
        else:
            j = min(k, i, n - 1 - i)
            d[i] = (x[i + j] - x[i - j]) / (2 * j * h)
    return d


def _to_next(d):
    out = np.empty_like(d)
    out[:-1] = d[1:]
    out[-1] = 2.0 * d[-1] - d[-2]
    return out


def _expected(y, h, k):
    v = _central(y, h, k)
    return _to_next(v), _to_next(_central(v, h, k))


# ---------------------------------------------------------------------------
# Framing (no subprocess)
# ---------------------------------------------------------------------------

def test_message_round_trip_is_lossless():
    a = np.array([0.0, -0.0, 1e-308, np.pi, np.nan, np.inf, -1.5e300])
    b = np.arange(3, dtype=np.float32)          # sent as float64
    buf = io.BytesIO()
    pw.write_message(buf, {"op": "x", "n": 1.5}, [a, b])
    pw.write_message(buf, {"op": "y"})
    buf.seek(0)
    head, arrays = pw.read_message(buf)
    assert head == {"op": "x", "n": 1.5}
    assert arrays[0].tobytes() == a.tobytes()    # bit for bit, NaN and -0.0 included
    assert arrays[1].dtype == np.float64 and arrays[1].tolist() == [0.0, 1.0, 2.0]
    assert arrays[0].flags.writeable
    assert pw.read_message(buf) == ({"op": "y"}, [])
    with pytest.raises(EOFError):
        pw.read_message(buf)


def test_truncated_message_is_a_protocol_error():
    buf = io.BytesIO()
    pw.write_message(buf, {"op": "run"}, [np.ones(4)])
    data = buf.getvalue()
    with pytest.raises(pw.ProtocolError):
        pw.read_message(io.BytesIO(data[:-3]))
    with pytest.raises(pw.ProtocolError):
        pw.read_message(io.BytesIO(data[:2]))


def test_fill_nan_interpolates_over_the_index():
    y = np.array([np.nan, 1.0, np.nan, np.nan, 4.0, np.nan])
    assert pw.fill_nan(y).tolist() == [1.0, 1.0, 2.0, 3.0, 4.0, 4.0]
    clean = np.array([1.0, 2.0])
    assert pw.fill_nan(clean) is clean
    with pytest.raises(ValueError):
        pw.fill_nan(np.full(3, np.nan))


# ---------------------------------------------------------------------------
# The worker through the client
# ---------------------------------------------------------------------------

def test_hello_lists_the_selftest(client):
    hello = client.hello(h=0.05)
    assert hello["protocol"] == pw.PROTOCOL
    names = [m["name"] for m in hello["methods"]]
    assert "selftest-central" in names
    st = next(m for m in hello["methods"] if m["name"] == "selftest-central")
    assert st["family"] == "selftest" and st["causal"] is False
    assert st["space"] == [{"name": "k", "low": 1.0, "high": 8.0, "log": False, "integer": True}]
    assert st["defaults"] == {"k": 1.0}
    # Debian's Python has no peer package: each one is reported with the reason.
    for pkg in peers.PEER_PACKAGES:
        assert pkg in hello["versions"] or pkg in hello["failed"]
    assert hello["pid"] == client.pid


def test_run_equals_a_direct_numpy_computation(client):
    h = 0.02
    y = _signal(h=h)
    for k in (1, 3, 8):
        v, a, seconds = client.run("selftest-central", h, {"k": k}, y)
        ev, ea = _expected(y, h, k)
        assert v.shape == y.shape and a.shape == y.shape
        # Exact: the same IEEE-754 operations in the same order on both sides
        # (no reduction, no library call), and the arrays travel as raw
        # float64 bytes, so the results are bit-identical.
        np.testing.assert_array_equal(v, ev)
        np.testing.assert_array_equal(a, ea)
        assert seconds >= 0.0


def test_a_run_puts_the_workers_cpu_time_on_the_tuners_clock(client, monkeypatch):
    # The tuner's time limits count CPU seconds (sidiff.tuning.clock); a peer run is spent in the worker,
    # which reports its own CPU time: that is what the client adds, once per run.
    from sidiff.tuning import clock
    got = []
    monkeypatch.setattr(clock, "add_child", got.append)
    y = _signal(n=400_000)
    t0 = time.perf_counter()
    client.run("selftest-central", 0.02, {"k": 3}, y)
    wall = time.perf_counter() - t0
    # The selftest is single-threaded NumPy: its CPU time is at most the wall time of the whole call.
    assert len(got) == 1 and 0.0 < got[0] <= wall
    # A run that gets no result (an error in the worker) counts its wall time instead.
    with pytest.raises(peers.PeerError):
        client.run("selftest-central", 0.02, {"k": 0}, y)
    assert len(got) == 2 and got[1] > 0.0


def test_run_fills_nan_samples_by_interpolation(client):
    h = 0.02
    y = _signal(n=200, h=h)
    y_missing = y.copy()
    y_missing[[0, 50, 51, 52, 199]] = np.nan
    filled = y_missing.copy()
    idx = np.arange(len(y))
    bad = np.isnan(filled)
    filled[bad] = np.interp(idx[bad], idx[~bad], y_missing[~bad])
    v, a, _ = client.run("selftest-central", h, {"k": 2}, y_missing)
    ev, ea = _expected(filled, h, 2)
    np.testing.assert_array_equal(v, ev)      # exact, as above: same operations
    np.testing.assert_array_equal(a, ea)
    assert np.all(np.isfinite(v)) and np.all(np.isfinite(a))


def test_error_is_reported_and_the_worker_keeps_serving(client):
    y = _signal(n=50)
    client.run("selftest-central", 0.02, {"k": 1}, y)
    pid = client.pid
    with pytest.raises(peers.PeerError) as info:
        client.run("selftest-central", 0.02, {"k": 0}, y)      # k < 1: ValueError in the method
    assert info.value.kind == "ValueError" and "k must be >= 1" in info.value.message
    with pytest.raises(peers.PeerError) as info:
        client.run("no-such-method", 0.02, {}, y)
    assert info.value.kind == "KeyError" and "selftest-central" in info.value.message
    with pytest.raises(peers.PeerError):
        client.run("selftest-central", 0.02, {"bogus": 1.0}, y)
    v, a, _ = client.run("selftest-central", 0.02, {"k": 1}, y)
    np.testing.assert_array_equal(v, _expected(y, 0.02, 1)[0])
    assert client.pid == pid and client.starts == 1


class _Alarm(Exception):
    pass


def test_interrupted_call_restarts_the_worker(client):
    y = _signal(n=100)
    client.run("selftest-central", 0.02, {"k": 1}, y)
    old = client.pid
    assert old is not None

    def handler(signum, frame):
        raise _Alarm()

    previous = signal.signal(signal.SIGALRM, handler)
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.3)
        with pytest.raises(_Alarm):
            client.sleep(30.0)                  # the alarm raises while the client waits on the pipe
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert not client.alive()
    with pytest.raises(ProcessLookupError):    # killed and reaped: no zombie left
        os.kill(old, 0)
    v, a, _ = client.run("selftest-central", 0.02, {"k": 2}, y)
    np.testing.assert_array_equal(v, _expected(y, 0.02, 2)[0])
    assert client.pid != old and client.starts == 2


def test_dead_worker_is_restarted(client):
    y = _signal(n=100)
    client.run("selftest-central", 0.02, {"k": 1}, y)
    old = client.pid
    os.kill(old, signal.SIGKILL)
    deadline = time.monotonic() + 30.0
    while client.alive() and time.monotonic() < deadline:
        time.sleep(0.01)
    assert not client.alive()
    v, _, _ = client.run("selftest-central", 0.02, {"k": 1}, y)
    np.testing.assert_array_equal(v, _expected(y, 0.02, 1)[0])
    assert client.pid != old


def test_close_stops_and_reaps_the_worker():
    c = peers.PeerClient(PYTHON)
    c.hello()
    pid = c.pid
    assert c.alive()
    c.close()
    assert not c.alive() and c.pid is None
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)


# ---------------------------------------------------------------------------
# Methods for the registry
# ---------------------------------------------------------------------------

def test_peer_methods_builds_lab_methods():
    methods, notes, versions = peers.peer_methods(PYTHON, include_selftest=True)
    by_name = {m.name: m for m in methods}
    assert "selftest-central" in by_name
    m = by_name["selftest-central"]
    assert isinstance(m, Method) and not m.causal and m.tunable and m.timed == peers.TIMED
    (k,) = m.params_space(0.02)
    assert (k.name, k.low, k.high, k.integer) == ("k", 1.0, 8.0, True)
    assert m.defaults(0.02) == {"k": 1.0}
    y = _signal(n=300)
    runner = m.make(0.02, {"k": 4})
    assert isinstance(runner, peers.PeerRunner) and np.isnan(runner.last_seconds)
    v, a = runner(y)
    ev, ea = _expected(y, 0.02, 4)
    np.testing.assert_array_equal(v, ev)
    np.testing.assert_array_equal(a, ea)
    assert runner.last_seconds >= 0.0
    v2, _ = m.run(y, 0.02, {})                 # defaults: k = 1
    np.testing.assert_array_equal(v2, _expected(y, 0.02, 1)[0])
    # Debian's Python lacks the peers (unless installed there): the notes say so.
    for pkg in peers.PEER_PACKAGES:
        assert pkg in versions or any(n.startswith(pkg + ": not installed") and "make compare" in n for n in notes)
    # Without the selftest, only real peers are listed.
    methods, _, _ = peers.peer_methods(PYTHON)
    assert all(m.family in ("pynumdiff", "derivative", "filterpy", "pykalman", "oneeuro") for m in methods)


def test_one_worker_per_process_and_interpreter():
    assert peers.client(PYTHON) is peers.client(PYTHON)
    methods, _, _ = peers.peer_methods(PYTHON, include_selftest=True)
    assert next(m for m in methods if m.name == "selftest-central").make(0.02, {}).peer is peers.client(PYTHON)


def test_missing_interpreter_gives_no_methods_and_a_note(tmp_path):
    missing = str(tmp_path / "no-venv" / "bin" / "python")
    methods, notes, versions = peers.peer_methods(missing, include_selftest=True)
    assert methods == [] and versions == {}
    # One note per package, in the words the report expects ("<package>: not installed").
    assert [n.split(":")[0] for n in notes] == ["pynumdiff", "derivative", "filterpy", "pykalman", "OneEuroFilter"]
    for n in notes:
        assert "not installed" in n and missing in n and "make compare" in n


def test_interpreter_that_cannot_run_the_worker_gives_a_note(tmp_path):
    fake = tmp_path / "python"
    fake.write_text("#!/bin/sh\nexit 3\n")
    fake.chmod(0o755)
    methods, notes, _ = peers.peer_methods(str(fake), include_selftest=True)
    assert methods == []
    assert len(notes) == len(peers.PEER_PACKAGES) and all("did not start" in n and str(fake) in n for n in notes)


def test_discovery_order(monkeypatch, tmp_path):
    monkeypatch.setenv(peers.ENV_VAR, str(tmp_path / "env-python"))
    assert peers.find_peer_python("/x/arg-python") == ("/x/arg-python", "argument")
    assert peers.find_peer_python() == (str(tmp_path / "env-python"), "$" + peers.ENV_VAR)
    monkeypatch.delenv(peers.ENV_VAR)
    path, origin = peers.find_peer_python()
    # The default is the folder `make compare` creates (PEER_VENV) at the repository's root.
    root = Path(__file__).resolve().parents[2]
    assert peers.DEFAULT_VENV == root / ".venv-peers"
    assert "PEER_VENV ?= .venv-peers" in (root / "Makefile").read_text(encoding="utf-8")
    venv = peers.DEFAULT_VENV / "bin" / "python"
    assert (path, origin) == ((str(venv), ".venv-peers") if venv.exists() else (None, ""))
    # A relative path is made absolute, symbolic links kept (a venv's python is one).
    monkeypatch.chdir(tmp_path)
    assert peers.find_peer_python("v/bin/python")[0] == str(tmp_path / "v" / "bin" / "python")


def test_worker_does_not_import_sidiff():
    # Standalone: the venv's interpreter has no sidiff. Checked on the source
    # (the module-level imports) and by running it in isolated mode.
    src = Path(pw.__file__).read_text()
    assert "import sidiff" not in src and "from sidiff" not in src and "from ." not in src
    import subprocess
    code = ("import runpy, sys; sys.argv = ['x']; "
            f"ns = runpy.run_path({str(pw.__file__)!r}, run_name='not_main'); "
            "print('sidiff' in sys.modules)")
    out = subprocess.run([PYTHON, "-I", "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
